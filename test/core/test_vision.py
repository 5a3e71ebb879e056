# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The two sensor loops and the robot-relative structure view."""

from artplan_ros.core.scenarios import parse_scenarios
from artplan_ros.core.types import Direction
from artplan_ros.core.vision import VisionSensor
from artplan_ros.core.workspace import GridRows
import numpy as np

MAP = """
scenarios:
- name: v
  map: |
    ...G.....
    .........
    ...#.....
    .........
    .........
    ......#..
    ...S.....
"""


def scen():
    return parse_scenarios(MAP)[0]


def test_loops_and_free_counts():
    s = scen()
    v = VisionSensor(near_range=1, far_range=4)
    r = v.sense(s.grid, s.start)
    assert r.free_front == 3 and r.far_front and not r.front      # obstacle at (2, 3)
    assert r.free_back == 0 and r.back and r.far_back              # map edge below
    assert r.free_left == 3 and r.far_left and not r.left          # edge after 3 cells
    assert r.free_right == 4 and not r.far_right                   # capped at far range
    r2 = v.sense(s.grid, (3, 3))
    assert r2.front and r2.free_front == 0


def test_rows_as_lists_read_like_the_array():
    """The vision node passes grid.tolist(), the engine GridRows: every cell reads as the array."""
    rng = np.random.default_rng(7)
    for _ in range(40):
        grid = (rng.random((int(rng.integers(1, 9)), int(rng.integers(1, 9)))) < 0.35)
        near = int(rng.integers(1, 4))
        v = VisionSensor(near_range=near, far_range=near + int(rng.integers(0, 4)))
        rows = grid.astype(np.uint8).tolist()
        lazy = GridRows(grid)                   # the in-process engine's rows, made on demand
        for cell in np.ndindex(grid.shape):
            assert v.sense(rows, cell) == v.sense(grid, cell)
            assert v.sense(lazy, cell) == v.sense(grid, cell)
            for d in Direction:
                free = v.free_count(rows, cell, d)
                dr, dc = d.delta
                cells = [(cell[0] + dr * k, cell[1] + dc * k) for k in range(1, free + 2)]
                assert all(not grid[c] for c in cells[:free])      # `free` free cells, then
                c = cells[free]                                    # an obstacle, the edge,
                assert (free == v.far_range or not (0 <= c[0] < grid.shape[0]
                        and 0 <= c[1] < grid.shape[1]) or grid[c])  # or the far range


def test_near_range_two():
    s = scen()
    r = VisionSensor(near_range=2, far_range=3).sense(s.grid, (4, 3))
    assert r.front and r.free_front == 1
    assert r.blocked(Direction.FORWARD) and r.free(Direction.FORWARD) == 1


def test_structure_view_is_robot_relative():
    s = scen()
    v = VisionSensor(view_rows=6, view_cols=6, rows_behind=1)
    view = v.structure_view(s.grid, s.start)
    assert view.shape == (6, 6) and view.dtype == np.uint8
    # robot at view row 4 (one row behind), column 3 (view_cols // 2)
    assert view[4 - 4, 3] == 1          # obstacle (2, 3): 4 rows ahead of the robot
    assert view[5, :].sum() == 0        # behind the robot: outside the map reads 0
    shifted = s.grid.copy()
    shifted = np.roll(shifted, 1, axis=1)
    assert np.array_equal(v.structure_view(shifted, (6, 4)), view)


def test_structure_views_stack_one_view_per_scenario():
    s = scen()
    v = VisionSensor(view_rows=6, view_cols=6, rows_behind=1)
    views = v.structure_views([s, s])
    assert views.shape == (2, 6, 6) and views.dtype == np.uint8
    assert np.array_equal(views[1], v.structure_view(s.grid, s.start))
    assert v.structure_views([]).shape == (0, 6, 6)


def test_outside_fill():
    s = scen()
    v = VisionSensor(view_rows=4, view_cols=4, rows_behind=1, outside=1)
    view = v.structure_view(s.grid, (6, 0))
    assert view[-1].all() and view[:, :2].all()
