"""ROS 2 message dicts (:mod:`robot_link.messages`) as CDR bytes, with their ``ros2msg`` schemas.

The message definitions and the serializer are rosbags' (pure Python, the ROS 2 Humble
definitions); a field a dict leaves out takes ROS's default (0, "", an empty sequence).

>>> codec = Codec()
>>> data = codec.serialize("std_msgs/msg/String", {"data": "hi"})
>>> codec.deserialize("std_msgs/msg/String", data).data
'hi'
>>> codec.schema("std_msgs/msg/String")
'string data'
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

NAME, BASE, ARRAY, SEQUENCE = 2, 1, 3, 4
"""rosbags' ``Nodetype`` numbers of a field's kind."""
NUMPY = {"bool": np.bool_, "int8": np.int8, "uint8": np.uint8, "int16": np.int16, "uint16": np.uint16,
         "int32": np.int32, "uint32": np.uint32, "int64": np.int64, "uint64": np.uint64,
         "float32": np.float32, "float64": np.float64, "byte": np.uint8, "char": np.uint8}
DISTRO = Stores.ROS2_HUMBLE
"""The message definitions recordings use: Humble's (Jazzy reads the same types)."""


@cache
def typestore(store: Stores = DISTRO) -> Typestore:
    return get_typestore(store)


class Codec:
    """Serialize message dicts of the types rosbags knows for one ROS 2 distribution."""

    def __init__(self, store: Stores = DISTRO) -> None:
        self.store = typestore(store)

    def schema(self, typename: str) -> str:
        """The ``ros2msg`` text of ``typename`` with its dependencies (as rosbag2 writes it)."""
        return self.store.generate_msgdef(typename, ros_version=2)[0].strip()

    def message(self, typename: str, data: dict[str, Any]) -> Any:
        """rosbags' message object of ``typename`` filled from ``data``."""
        _, fields = self.store.fielddefs[typename]
        return self.store.types[typename](**{name: self._value(kind, data.get(name)) for name, kind in fields})

    def _value(self, kind: tuple, value: Any) -> Any:
        node, rest = kind
        if node == NAME:
            return self.message(rest, value or {})
        if node == BASE:
            base = rest[0]
            if value is None:
                return "" if base in ("string", "wstring") else NUMPY[base](0).item()
            return str(value) if base in ("string", "wstring") else NUMPY[base](value).item()
        (item, size) = rest
        if item[0] == BASE and item[1][0] in NUMPY:
            array = np.asarray([] if value is None else value, dtype=NUMPY[item[1][0]])
            return np.zeros(size, dtype=array.dtype) if node == ARRAY and value is None else array
        items = [] if value is None else list(value)
        if node == ARRAY and not items:
            items = [None] * size
        return [self._value(item, v) for v in items]

    def serialize(self, typename: str, data: dict[str, Any]) -> bytes:
        """CDR (little-endian, with its 4-byte encapsulation header) of the message ``data``."""
        return bytes(self.store.serialize_cdr(self.message(typename, data), typename))

    def deserialize(self, typename: str, data: bytes) -> Any:
        return self.store.deserialize_cdr(data, typename)
