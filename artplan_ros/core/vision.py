# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The simulated vision sensor (paper, sec. 3.1) and the structure view for the recognizer.

Two sensor loops look along the four directions from the robot cell:
the near loop (``near_range`` cells, contact range) gives the front/left/right/back
flags the search strategy branches on; the far loop (``far_range`` cells) looks
further and counts the free cells before the first obstacle or the map edge
(``free_*``, capped at ``far_range``). The map edge counts as an obstacle.
"""

from __future__ import annotations

import numpy as np

from .types import Direction, SensorReading

_ORDER = (Direction.FORWARD, Direction.BACKWARD, Direction.LEFT, Direction.RIGHT)

#: The robot's structure view (what the vision node declares; the constructor keeps the
#: full 20 x 20 window): 7 columns, the start column and 3 on each side, the corridor in
#: which the random structures put an obstacle (docs/paper-readings.md, part 1).
VIEW_DEFAULTS = {'view_cols': 7}


class VisionSensor:
    """
    The robot's sensor: near and far flags, free cells and the structure view.

    Parameters: near_range 1..far_range, far_range 1..64 cells; view_rows x view_cols
    window with `rows_behind` rows behind the robot; out-of-map cells read as `outside`.
    """

    def __init__(self, near_range: int = 1, far_range: int = 4, view_rows: int = 20,
                 view_cols: int = 20, rows_behind: int = 2, outside: int = 0):
        if not 1 <= near_range <= far_range:
            raise ValueError('need 1 <= near_range <= far_range')
        if view_rows < 1 or view_cols < 1 or not 0 <= rows_behind < view_rows:
            raise ValueError('bad view shape')
        self.near_range = int(near_range)
        self.far_range = int(far_range)
        self.view_rows = int(view_rows)
        self.view_cols = int(view_cols)
        self.rows_behind = int(rows_behind)
        self.outside = int(outside)

    def free_count(self, grid, pos: tuple[int, int], direction: Direction) -> int:
        """Count free cells from pos along direction to an obstacle or the edge (<= far_range)."""
        return free_runs(grid, (int(pos[0]), int(pos[1])), self.far_range)[_ORDER.index(direction)]

    def sense(self, grid, pos: tuple[int, int]) -> SensorReading:
        """
        Sense with both loops at `pos`: near flags within near_range, far within far_range.

        `grid` is the work space as a 2-D array or as its rows (`grid.tolist()`, which a
        node keeps for an episode, or the in-process work space's GridRows of bytes rows:
        read cell by cell, lists and bytes are faster than an array).
        """
        pos = (int(pos[0]), int(pos[1]))
        far = self.far_range
        f, b, l, r = free_runs(grid, pos, far)  # noqa: E741 (l: left, as in the paper's flags)
        near = self.near_range
        # by position (every step; keywords cost more): position, front, left, right, back,
        # far_front, far_left, far_right, far_back, free_front, free_left, free_right,
        # free_back, near_range, far_range
        return SensorReading(pos, f < near, l < near, r < near, b < near,
                             f < far, l < far, r < far, b < far,
                             f, l, r, b, near, far)

    @property
    def robot_cell(self) -> tuple[int, int]:
        """(row, col) of the robot in its structure view."""
        return self.view_rows - self.rows_behind - 1, self.view_cols // 2

    def structure_view(self, grid: np.ndarray, pos: tuple[int, int]) -> np.ndarray:
        """
        Robot-relative window (uint8, 1 = obstacle) of the work space in front of the robot.

        Rows run from view_rows - rows_behind - 1 rows ahead of the robot to
        rows_behind rows behind it; columns are centred on the robot
        (view_cols // 2 to its left). Cells outside the map read `outside`
        (0 by default, so the recognizer classifies obstacles, not map borders).
        """
        n, m = grid.shape
        r0 = int(pos[0]) - (self.view_rows - self.rows_behind - 1)
        c0 = int(pos[1]) - self.view_cols // 2
        view = np.full((self.view_rows, self.view_cols), self.outside, dtype=np.uint8)
        rs, re = max(r0, 0), min(r0 + self.view_rows, n)
        cs, ce = max(c0, 0), min(c0 + self.view_cols, m)
        if rs < re and cs < ce:
            view[rs - r0:re - r0, cs - c0:ce - c0] = grid[rs:re, cs:ce]
        return view

    def structure_views(self, scenarios) -> np.ndarray:
        """
        Return the structure view at each scenario's start.

        (P, view_rows, view_cols) uint8: the structure view at each scenario's start, the
        samples the recognizer is trained and tested on.
        """
        return np.array([self.structure_view(s.grid, s.start) for s in scenarios],
                        dtype=np.uint8).reshape(-1, self.view_rows, self.view_cols)


def free_runs(grid, pos: tuple[int, int], limit: int) -> tuple[int, int, int, int]:
    """
    Return the free cells from `pos` front, back, left and right (the order of _ORDER).

    Each count runs to an obstacle or the edge, at most `limit`. One call for the four
    directions: the vision node senses every lock-step step, and four calls cost it twice.
    """
    r, c = pos
    n = len(grid)
    row = grid[r]
    m = len(row)
    f = 0
    while f < limit and r - f > 0 and not grid[r - f - 1][c]:
        f += 1
    b = 0
    while b < limit and r + b + 1 < n and not grid[r + b + 1][c]:
        b += 1
    left = 0
    while left < limit and c - left > 0 and not row[c - left - 1]:
        left += 1
    right = 0
    while right < limit and c + right + 1 < m and not row[c + right + 1]:
        right += 1
    return f, b, left, right


def shift_views(views: np.ndarray, dr: int, dc: int) -> np.ndarray:
    """
    Move every structure of a (P, n, m) view stack by (dr, dc) cells.

    Cells moved in are free and none wrap round: the translated structures the
    recognizer's invariance claims are measured on (tests and bench.generalisation).
    """
    out = np.zeros_like(views)
    n, m = views.shape[1:]
    out[:, max(dr, 0):n + min(dr, 0), max(dc, 0):m + min(dc, 0)] = \
        views[:, max(-dr, 0):n + min(-dr, 0), max(-dc, 0):m + min(-dc, 0)]
    return out
