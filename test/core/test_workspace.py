# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Moves of distance d stop at contact; the robot never enters an obstacle."""

from artplan_ros.core.scenarios import parse_scenarios
from artplan_ros.core.types import Direction, Move
from artplan_ros.core.workspace import WorkSpace
from hypothesis import given, settings
from hypothesis import strategies as st

MAP = """
scenarios:
- name: w
  map: |
    G......
    .......
    ..#....
    .......
    S......
"""


def ws():
    return WorkSpace(parse_scenarios(MAP)[0])


def test_free_move():
    w = ws()
    out = w.apply(Move(Direction.RIGHT, 3))
    assert out.moved == 3 and not out.collision and out.position == (4, 3)


def test_stops_at_obstacle_contact():
    w = ws()
    w.apply(Move(Direction.RIGHT, 2))
    out = w.apply(Move(Direction.FORWARD, 4))
    assert out.position == (3, 2) and out.moved == 1 and out.collision
    assert w.collisions == 1 and w.path_length == 3


def test_stops_at_edge_and_goal_flag():
    w = ws()
    out = w.apply(Move(Direction.LEFT, 2))
    assert out.moved == 0 and out.collision and out.position == (4, 0)
    out = w.apply(Move(Direction.FORWARD, 9))
    assert out.position == (0, 0) and out.collision and out.reached_goal


@given(st.lists(st.tuples(st.sampled_from(list(Direction)), st.integers(1, 6)), max_size=30))
@settings(max_examples=60, deadline=None)
def test_never_enters_obstacle(moves):
    w = ws()
    for d, n in moves:
        before = w.position
        out = w.apply(Move(d, n))
        assert w.is_free(out.position)
        assert out.moved <= n and out.collision == (out.moved < n)
        dr, dc = d.delta
        assert out.position == (before[0] + dr * out.moved, before[1] + dc * out.moved)
