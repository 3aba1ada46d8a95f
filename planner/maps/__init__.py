"""Maps: occupancy images and ROS map_server YAML, roadmap files beside them, automatic roadmaps,
the way back to a roadmap through free space.

``occupancy`` reads maps (:func:`load_map`, :func:`load_map_bytes`, :class:`OccupancyMap`; the
one reader of the formats, :func:`is_map_yaml` and :func:`read_map_yaml`; :func:`roadmap_map`,
the map a roadmap file records); ``files`` keeps each map's roadmap file beside it
(:func:`open_roadmap`, :func:`save_roadmap`); ``autoroadmap`` builds a roadmap from a map's free
space (:func:`auto_roadmap`); ``way_back`` finds the ways from a point back to a roadmap's nodes
through free space; ``cells`` pools pixels into cells for large maps.
"""

from planner.maps.autoroadmap import AutoRoadmap, auto_roadmap, default_spacing
from planner.maps.files import map_ref, open_roadmap, roadmap_path, save_roadmap
from planner.maps.occupancy import (
    DEFAULT_RESOLUTION,
    MAX_PIXELS,
    OccupancyMap,
    is_map_yaml,
    load_map,
    load_map_bytes,
    map_from_array,
    parse_map_yaml,
    read_map_yaml,
    roadmap_map,
)

__all__ = [
    "DEFAULT_RESOLUTION",
    "MAX_PIXELS",
    "AutoRoadmap",
    "OccupancyMap",
    "auto_roadmap",
    "default_spacing",
    "is_map_yaml",
    "load_map",
    "load_map_bytes",
    "map_from_array",
    "map_ref",
    "open_roadmap",
    "parse_map_yaml",
    "read_map_yaml",
    "roadmap_map",
    "roadmap_path",
    "save_roadmap",
]
