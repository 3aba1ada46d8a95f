"""A recording (:mod:`robot_link.recording`) as an MCAP file with ROS 2 schemas (docs/ros.md).

The file is what ``ros2 bag record -s mcap`` writes: profile ``ros2``, ``ros2msg`` schemas,
``cdr`` messages, and each channel's ``offered_qos_profiles`` (latched topics transient-local,
so a player republishes ``/map`` as map_server does). It is written atomically.
"""

from __future__ import annotations

import io
from pathlib import Path

from mcap.writer import CompressionType, Writer

from planner.io.atomic import write_bytes_atomic
from robot_link.cdr import Codec
from robot_link.recording import Recording, Topic

RELIABLE, VOLATILE, TRANSIENT_LOCAL, KEEP_LAST = 1, 2, 1, 1
"""rmw's numbers (Humble's bag metadata) for reliability, durability and history."""


def qos_profile(topic: Topic) -> str:
    """The ``offered_qos_profiles`` YAML rosbag2 keeps per topic: reliable, keep last 1 when
    latched (transient local), else volatile with depth 10.

    >>> "durability: 1" in qos_profile(Topic("/map", "nav_msgs/msg/OccupancyGrid", latched=True))
    True
    """
    durability = TRANSIENT_LOCAL if topic.latched else VOLATILE
    depth = 1 if topic.latched else 10
    forever = "{sec: 2147483647, nsec: 4294967295}"
    return (f"- history: {KEEP_LAST}\n  depth: {depth}\n  reliability: {RELIABLE}\n  durability: {durability}\n"
            f"  deadline: {forever}\n  lifespan: {forever}\n  liveliness: 1\n"
            f"  liveliness_lease_duration: {forever}\n  avoid_ros_namespace_conventions: false\n")


def mcap_bytes(recording: Recording) -> bytes:
    """The recording as MCAP bytes, messages in time order."""
    codec = Codec()
    out = io.BytesIO()
    writer = Writer(out, compression=CompressionType.ZSTD)
    writer.start(profile="ros2", library="eltlvis")
    schemas: dict[str, int] = {}
    channels: dict[str, int] = {}
    for topic in recording.topics.values():
        if topic.typename not in schemas:
            schemas[topic.typename] = writer.register_schema(
                topic.typename, "ros2msg", codec.schema(topic.typename).encode())
        channels[topic.name] = writer.register_channel(
            topic.name, "cdr", schemas[topic.typename], {"offered_qos_profiles": qos_profile(topic)})
    for sequence, (t, name, message) in enumerate(recording.in_order()):
        ns = int(round(t * 1e9))
        data = codec.serialize(recording.topics[name].typename, message)
        writer.add_message(channels[name], log_time=ns, data=data, publish_time=ns, sequence=sequence)
    writer.finish()
    return out.getvalue()


def write_mcap(path: str | Path, recording: Recording) -> None:
    """Write the recording to ``path`` as MCAP, atomically."""
    write_bytes_atomic(path, mcap_bytes(recording))
