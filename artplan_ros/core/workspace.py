# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The work space: the n x m binary occupancy matrix (paper, sec. 3.2) and the robot in it."""

from __future__ import annotations

import numpy as np

from .scenarios import Scenario
from .types import Move, MoveOutcome


class GridRows(dict):
    """
    A grid's rows, each made when first read: `rows[r][c]` is 1 where `grid[r][c]` is set.

    Row index -> the row as bytes (0 free, 1 obstacle), filled on first access
    (dict.__missing__), and len() is the grid's row count, so VisionSensor.sense reads it as
    it reads the grid. The in-process engine's sensor and work space read the map cell by
    cell: a bytes or list cell reads faster than a numpy array's, and a row's bytes cost a
    copy of the row (tolist() costs a Python object per cell, several times more), made
    only for the rows touched. Only indexed: iterating gives row indices.
    """

    __slots__ = ('grid',)

    def __init__(self, grid):
        super().__init__()
        self.grid = np.asarray(grid, dtype=bool)

    def __missing__(self, r: int) -> bytes:
        row = self[r] = self.grid[r].tobytes()
        return row

    def __len__(self) -> int:
        return len(self.grid)


class WorkSpace:
    """Robot pose, goal and moves of distance d; a move stops at contact (a collision)."""

    def __init__(self, scenario: Scenario):
        self.grid = np.asarray(scenario.grid, dtype=bool)
        self.rows, self.cols = self.grid.shape
        self.cells = GridRows(self.grid)        # rows as bytes, made when first touched
        self.start = tuple(scenario.start)
        self.goal = tuple(scenario.goal)
        self.position = self.start
        self.path_length = 0
        self.collisions = 0

    def is_free(self, cell: tuple[int, int]) -> bool:
        r, c = cell
        if not (0 <= r < self.rows and 0 <= c < self.cols):
            return False
        return not self.cells[r][c]             # a row per touch, not the map per episode

    def apply(self, move: Move) -> MoveOutcome:
        """Move cell by cell; stop before an obstacle or the edge (collision=True)."""
        dr, dc = move.direction.delta
        r, c = self.position
        moved, want = 0, move.distance
        rows, cols, cells = self.rows, self.cols, self.cells
        while moved < want:                     # is_free, inlined: a call per cell costs more
            nr, nc = r + dr, c + dc
            if not (0 <= nr < rows and 0 <= nc < cols) or cells[nr][nc]:
                break
            r, c = nr, nc
            moved += 1
        collision = moved < want
        self.position = (r, c)
        self.path_length += moved
        self.collisions += int(collision)
        # by position: move, moved, collision, position, reached_goal (every step)
        return MoveOutcome(move, moved, collision, self.position, self.position == self.goal)
