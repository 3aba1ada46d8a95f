"""The sketch file, the match a stroke gets, and the input checks every entry point shares.

>>> Sketch(points=((0.0, 0.0), (1.0, 2.0))).points
((0.0, 0.0), (1.0, 2.0))
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np
from pydantic import FiniteFloat

from planner.errors import SketchError
from planner.io.fileformat import FileModel
from planner.roadmap import Roadmap
from planner.planning.ts import TransitionSystem


class Sketch(FileModel):
    """A sketch file: the raw stroke in map metres (docs/design/contracts.md, "Sketch").

    >>> Sketch.model_validate({"format": "eltlvis-sketch", "version": 1, "points": [[0, 0], [1, 2]]}).points
    ((0.0, 0.0), (1.0, 2.0))
    """

    FORMAT: ClassVar[str] = "eltlvis-sketch"
    ERROR: ClassVar[type[SketchError]] = SketchError
    WHAT: ClassVar[str] = "sketch"

    format: Literal["eltlvis-sketch"] = "eltlvis-sketch"
    version: int = 1
    points: tuple[tuple[FiniteFloat, FiniteFloat], ...]


@dataclass(frozen=True)
class Match:
    """A Best Matching Path: ``path[i]`` is the node matched to sample ``samples[i]`` (``p^0``)."""

    path: tuple[str, ...]
    nodes: tuple[str, ...]
    """``path`` with consecutive repeats collapsed: the places the robot passes."""
    cwpd: float
    samples: tuple[tuple[float, float], ...]
    start: str
    end: str
    method: str

    def to_json(self) -> dict[str, object]:
        """The docs/design/contracts.md ``match`` output (without ``time_ms``, which the caller measures)."""
        return {
            "start": self.start,
            "end": self.end,
            "samples": [list(p) for p in self.samples],
            "path": list(self.path),
            "nodes": list(self.nodes),
            "cwpd": self.cwpd,
            "method": self.method,
        }


def _as_ts(roadmap: Roadmap | TransitionSystem) -> TransitionSystem:
    if isinstance(roadmap, TransitionSystem):
        return roadmap
    if not roadmap.nodes:
        raise SketchError("roadmap", "nodes", "the roadmap has no nodes; add nodes in Roadmap mode before sketching")
    return TransitionSystem.from_roadmap(roadmap)


def _as_points(points: object, what: str) -> np.ndarray:
    try:
        array = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise SketchError("sketch", what, "expected a list of [x, y] points") from None
    if array.ndim != 2 or array.shape[1] != 2:
        if array.size == 0:
            array = array.reshape(0, 2)
        else:
            raise SketchError("sketch", what, f"expected a list of [x, y] points, got shape {array.shape}")
    if len(array) < 2:
        raise SketchError(
            "sketch", what, f"a sketch needs at least 2 points, got {len(array)}: drag from one node to another"
        )
    bad = np.flatnonzero(~np.isfinite(array).all(axis=1))
    if len(bad):
        raise SketchError("sketch", f"{what}[{bad[0]}]", f"not a finite number: {array[bad[0]].tolist()}")
    return array


def _check_settings(distance: float, angle_deg: float) -> None:
    if not (isinstance(distance, (int, float)) and math.isfinite(distance) and distance > 0):
        raise SketchError("sketch", "distance", f"the sample spacing must be a positive number of metres, got {distance!r}")
    if not (isinstance(angle_deg, (int, float)) and 0 <= angle_deg <= 180):
        raise SketchError("sketch", "angle", f"the heading change must be between 0 and 180 degrees, got {angle_deg!r}")


def _node_index(ts: TransitionSystem, node: str, what: str) -> int:
    if node not in ts.index:
        raise SketchError("sketch", what, f"no such node {node!r} in the roadmap")
    return ts.index[node]
