# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The lock-step ring's three messages (Move, MoveResult, SensorFlags) as CDR bytes.

Why: rclpy turns every message it takes into a Python message object (a property set per
field, the header's Header and Time objects) and every message it publishes back into C
(a property read per field): 20-40 us per message here, six times per lock-step step, more
than the nodes' own work in the step. The ring's nodes subscribe with `raw=True` and
publish bytes (both public rclpy API); this module packs and reads those bytes with one
precompiled `struct` each. The wire format is the one rclpy's serializer writes (plain
CDR, little endian, zeros in the padding; test/nodes/test_wire.py reads each with the
other, field by field), so the topics, their types and every other subscriber (the
recorder's bags, RViz, `ros2 topic echo`) are unchanged. A message in another encoding
(big endian, from another machine) is read by rclpy's own `deserialize_message`; a
malformed one is a BadInput naming the topic.

`Reader.read` returns an object with the message's field names (and `header.stamp.sec`,
`.nanosec`, `header.frame_id`), so the nodes' checks and convert.py's functions read it as
they read a message.
"""

from __future__ import annotations

from collections import namedtuple
import struct

from artplan_msgs.msg import Move, MoveResult, SensorFlags
from artplan_ros.errors import BadInput
from rclpy.serialization import deserialize_message

#: the encapsulation header rclpy's serializer writes: plain CDR, little endian, no options
ENCAPSULATION = b'\x00\x01\x00\x00'
_U32 = struct.Struct('<I')


class Stamp:
    """builtin_interfaces/Time of a message read from bytes."""

    __slots__ = ('sec', 'nanosec')

    def __init__(self, sec: int, nanosec: int) -> None:
        self.sec, self.nanosec = sec, nanosec


class Header:
    """std_msgs/Header of a message read from bytes."""

    __slots__ = ('stamp', 'frame_id')

    def __init__(self, stamp: Stamp, frame_id: str) -> None:
        self.stamp, self.frame_id = stamp, frame_id


class Layout:
    """
    One ring message: `header`, then fixed-size fields (`fmt`, `names`), then `run_id`.

    `fmt` holds the CDR padding between the fields as `x` and ends 4-aligned, so the
    fields sit at the same offsets after any frame_id (it starts 4-aligned too).
    """

    def __init__(self, msg_type, fmt: str, names: tuple[str, ...]) -> None:
        self.msg_type, self.names = msg_type, names
        self.fixed = struct.Struct('<' + fmt)
        assert self.fixed.size % 4 == 0, fmt
        self.topic = {Move: 'move', MoveResult: 'move_result',
                      SensorFlags: 'sensor_flags'}[msg_type]
        # a tuple class with the message's field names: what the nodes read
        self.view = namedtuple(msg_type.__name__ + 'View', ('header',) + names + ('run_id',))


MOVE = Layout(Move, 'IIBxH', ('episode', 'step', 'direction', 'distance'))
MOVE_RESULT = Layout(MoveResult, 'IIBxHH?xii?3x', (
    'episode', 'step', 'direction', 'requested', 'moved', 'collision', 'row', 'col',
    'reached_goal'))
SENSOR_FLAGS = Layout(SensorFlags, 'IIii8?6HBxHH2?', (
    'episode', 'step', 'row', 'col', 'front', 'left', 'right', 'back',
    'far_front', 'far_left', 'far_right', 'far_back',
    'free_front', 'free_left', 'free_right', 'free_back', 'near_range', 'far_range',
    'direction', 'requested', 'moved', 'collision', 'reached_goal'))


def _string(text: str) -> bytes:
    """Return a CDR string: uint32 length with the NUL, the UTF-8 bytes, the NUL."""
    raw = text.encode('utf-8') + b'\x00'
    return _U32.pack(len(raw)) + raw


class Writer:
    """
    Pack one publisher's messages of a Layout: its frame_id and run_id are fixed.

    `pack(sec, nanosec, *fields)` takes the fixed fields in the Layout's order.
    """

    def __init__(self, layout: Layout, run_id: str = '', frame_id: str = '') -> None:
        frame = _string(frame_id)
        frame += b'\x00' * (-len(frame) % 4)         # the fields start 4-aligned
        tail = _string(run_id)
        self._struct = struct.Struct(f'<4siI{len(frame)}s{layout.fixed.format[1:]}'
                                     f'{len(tail)}s')
        self._frame, self._tail = frame, tail

    def pack(self, sec: int, nanosec: int, *fields) -> bytes:
        return self._struct.pack(ENCAPSULATION, sec, nanosec, self._frame, *fields, self._tail)


class Reader:
    """Read one subscription's bytes of a Layout (rclpy's deserializer for another encoding)."""

    def __init__(self, layout: Layout) -> None:
        self.layout = layout
        self._fixed = layout.fixed
        self._view = layout.view

    def read(self, data: bytes):
        """Return the message's fields as an object (a message of the type, another encoding)."""
        try:
            if data[:2] != ENCAPSULATION[:2]:
                return deserialize_message(bytes(data), self.layout.msg_type)
            sec, nanosec, n = struct.unpack_from('<iII', data, 4)
            if n < 1:
                raise ValueError('frame_id without its terminating NUL')
            at = 16 + n
            frame = data[16:at - 1].decode('utf-8')
            at += -(at - 4) % 4
            values = self._fixed.unpack_from(data, at)
            at += self._fixed.size
            (m,) = _U32.unpack_from(data, at)
            if m < 1 or at + 4 + m > len(data):
                raise ValueError('run_id runs past the end of the message')
            run_id = data[at + 4:at + 3 + m].decode('utf-8')
        except BadInput:
            raise
        except Exception as exc:  # noqa: BLE001 - any malformed byte string is bad input
            raise BadInput(f'malformed {self.layout.topic} message ({len(data)} bytes): '
                           f'{type(exc).__name__}: {exc}') from None
        return self._view(Header(Stamp(sec, nanosec), frame), *values, run_id)


def grid_stamp(data: bytes) -> tuple[tuple[int, int], bytes]:
    """
    Return an OccupancyGrid's `info.map_load_time` (sec, nanosec) and its bytes without stamps.

    For a subscriber that pairs grids by their episode stamp and compares two of them (the
    planner's structure views: nodes/planner.py) without building the message (the int8
    cells, three nested messages; 0.1-0.2 ms here): the header's stamp and map_load_time
    are cut out of the bytes, the rest (frame, resolution, size, origin, cells) compared.
    Another encoding is read by rclpy's deserializer; malformed bytes are a BadInput.
    """
    if data[:2] != ENCAPSULATION[:2]:          # another encoding: rclpy reads it
        from nav_msgs.msg import OccupancyGrid
        from rclpy.serialization import serialize_message
        try:
            msg = deserialize_message(bytes(data), OccupancyGrid)
        except Exception as exc:  # noqa: BLE001 - any malformed byte string is bad input
            raise BadInput(f'malformed OccupancyGrid message ({len(data)} bytes): '
                           f'{type(exc).__name__}: {exc}') from None
        return (int(msg.info.map_load_time.sec), int(msg.info.map_load_time.nanosec)), \
            grid_stamp(serialize_message(msg))[1]
    try:
        # CDR aligns each field to its size, counted from the end of the encapsulation (4);
        # the padding bytes are whatever the serializer's buffer held: left out too
        (n,) = _U32.unpack_from(data, 12)
        frame = 16 + n                              # header.frame_id's end
        at = frame + (-(frame - 4) % 4)             # info.map_load_time
        sec, nanosec = struct.unpack_from('<iI', data, at)
        pose = at + 20                              # after resolution, width, height
        pose += -(pose - 4) % 8                     # info.origin: seven float64
        cells = pose + 56
        (m,) = _U32.unpack_from(data, cells)
        end = cells + 4 + m
        if n < 1 or not end <= len(data) <= end + 3:      # + the payload's padding to 4
            raise ValueError('the fields do not end where the message does')
    except BadInput:
        raise
    except Exception as exc:  # noqa: BLE001 - any malformed byte string is bad input
        raise BadInput(f'malformed OccupancyGrid message ({len(data)} bytes): '
                       f'{type(exc).__name__}: {exc}') from None
    return (sec, nanosec), b''.join((data[12:frame], data[at + 8:at + 20], data[pose:end]))
