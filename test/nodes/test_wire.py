# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
nodes/wire.py against rclpy's own serializer: the ring's bytes are the messages' CDR.

Each of the three ring messages with random field values, stamps and frame_id / run_id
lengths (the CDR alignment after a string depends on its length): the bytes wire.py packs
are read back by rclpy's `deserialize_message` with every field equal, and wire.py reads
rclpy's `serialize_message` bytes with every field equal; malformed bytes are a BadInput
naming the topic.
"""

from __future__ import annotations

import random

from artplan_ros.errors import BadInput
from artplan_ros.nodes.wire import MOVE, MOVE_RESULT, Reader, SENSOR_FLAGS, Writer
import pytest
from rclpy.serialization import deserialize_message, serialize_message

LAYOUTS = {'move': MOVE, 'move_result': MOVE_RESULT, 'sensor_flags': SENSOR_FLAGS}

_RANGES = {'boolean': None, 'uint8': (0, 2 ** 8), 'uint16': (0, 2 ** 16),
           'uint32': (0, 2 ** 32), 'int32': (-2 ** 31, 2 ** 31)}


def _random_message(layout, rnd: random.Random):
    """Return (message, its fixed field values in the layout's order)."""
    msg = layout.msg_type()
    types = layout.msg_type.get_fields_and_field_types()
    assert set(types) == set(layout.names) | {'header', 'run_id'}   # no field left out
    values = []
    for name in layout.names:
        bounds = _RANGES[types[name]]
        value = rnd.random() < 0.5 if bounds is None else rnd.randrange(*bounds)
        setattr(msg, name, value)
        values.append(value)
    msg.run_id = rnd.choice(['', 'r', 'run_1', 'run_19458_5e3163', 'ü' * rnd.randrange(4)])
    msg.header.frame_id = 'f' * rnd.randrange(0, 9)
    msg.header.stamp.sec = rnd.randrange(-2 ** 31, 2 ** 31)
    msg.header.stamp.nanosec = rnd.randrange(0, 10 ** 9)
    return msg, values


def _same(read, msg, layout) -> None:
    for name in layout.names + ('run_id',):
        assert getattr(read, name) == getattr(msg, name), name
    assert (read.header.stamp.sec, read.header.stamp.nanosec, read.header.frame_id) == (
        msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id)


@pytest.mark.parametrize('topic', sorted(LAYOUTS))
def test_packed_bytes_are_the_message_for_rclpy(topic):
    layout, rnd = LAYOUTS[topic], random.Random(topic)
    for _ in range(200):
        msg, values = _random_message(layout, rnd)
        data = Writer(layout, run_id=msg.run_id, frame_id=msg.header.frame_id).pack(
            msg.header.stamp.sec, msg.header.stamp.nanosec, *values)
        assert len(data) == len(serialize_message(msg))
        _same(deserialize_message(data, layout.msg_type), msg, layout)


@pytest.mark.parametrize('topic', sorted(LAYOUTS))
def test_rclpy_bytes_read_as_the_message(topic):
    layout, rnd = LAYOUTS[topic], random.Random(topic + 'read')
    reader = Reader(layout)
    for _ in range(200):
        msg, _ = _random_message(layout, rnd)
        _same(reader.read(serialize_message(msg)), msg, layout)


@pytest.mark.parametrize('topic', sorted(LAYOUTS))
def test_malformed_bytes_are_bad_input_naming_the_topic(topic):
    layout = LAYOUTS[topic]
    msg, _ = _random_message(layout, random.Random(1))
    msg.run_id = 'run_1'
    data = serialize_message(msg)
    reader = Reader(layout)
    for bad in (data[:len(data) - 3], data[:10], data[:4] + b'\xff' * (len(data) - 4)):
        with pytest.raises(BadInput, match=f'malformed {topic} message'):
            reader.read(bad)


def _random_grid(rnd: random.Random):
    from nav_msgs.msg import OccupancyGrid
    msg = OccupancyGrid()
    msg.header.frame_id = 'b' * rnd.randrange(0, 9)
    msg.header.stamp.sec, msg.header.stamp.nanosec = rnd.randrange(2 ** 31), rnd.randrange(10 ** 9)
    t = msg.info.map_load_time
    t.sec, t.nanosec = rnd.randrange(2 ** 31), rnd.randrange(10 ** 9)
    msg.info.resolution = rnd.choice([0.05, 1.0])
    msg.info.width, msg.info.height = rnd.randrange(1, 9), rnd.randrange(1, 9)
    msg.info.origin.position.x = -float(rnd.randrange(9))
    msg.data = [rnd.choice([0, 100]) for _ in range(msg.info.width * msg.info.height)]
    return msg


def test_grid_stamp_reads_the_episode_stamp_and_cuts_out_only_the_stamps():
    """grid_stamp: map_load_time as rclpy wrote it; the rest compared byte for byte."""
    from artplan_ros.nodes.wire import grid_stamp
    rnd = random.Random('grid')
    for _ in range(200):
        msg = _random_grid(rnd)
        key, rest = grid_stamp(serialize_message(msg))
        assert key == (msg.info.map_load_time.sec, msg.info.map_load_time.nanosec)
        # other stamps, the same grid: the same rest
        msg.header.stamp.sec, msg.info.map_load_time.nanosec = 7, 8
        assert grid_stamp(serialize_message(msg))[1] == rest
        # one thing changed that is not a stamp: another rest
        what = rnd.choice(['cell', 'frame', 'origin', 'resolution'])
        if what == 'cell':
            data = list(msg.data)
            data[rnd.randrange(len(data))] ^= 100
            msg.data = data
        elif what == 'frame':
            msg.header.frame_id += 'x'
        elif what == 'origin':
            msg.info.origin.position.x -= 1.0
        else:
            msg.info.resolution *= 2
        assert grid_stamp(serialize_message(msg))[1] != rest, what


def test_grid_stamp_refuses_truncated_bytes():
    from artplan_ros.nodes.wire import grid_stamp
    data = serialize_message(_random_grid(random.Random(3)))
    for cut in (2, 14, 20):
        with pytest.raises(BadInput, match='malformed OccupancyGrid'):
            grid_stamp(data[:cut])
