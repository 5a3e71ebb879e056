# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The work space: the n x m binary occupancy matrix (paper, sec. 3.2) and the robot in it."""

from __future__ import annotations

import numpy as np

from .scenarios import Scenario
from .types import Move, MoveOutcome


class WorkSpace:
    """Robot pose, goal and moves of distance d; a move stops at contact (a collision)."""

    def __init__(self, scenario: Scenario):
        self.grid = np.asarray(scenario.grid, dtype=bool)
        self.rows, self.cols = self.grid.shape
        self._cells: list = [None] * self.rows  # rows as Python lists, made when first touched
        self.start = tuple(scenario.start)
        self.goal = tuple(scenario.goal)
        self.position = self.start
        self.path_length = 0
        self.collisions = 0

    def is_free(self, cell: tuple[int, int]) -> bool:
        r, c = cell
        if not (0 <= r < self.rows and 0 <= c < self.cols):
            return False
        row = self._cells[r]
        if row is None:                         # a row per touch, not the map per episode
            row = self._cells[r] = self.grid[r].tolist()
        return not row[c]

    def apply(self, move: Move) -> MoveOutcome:
        """Move cell by cell; stop before an obstacle or the edge (collision=True)."""
        dr, dc = move.direction.delta
        r, c = self.position
        moved, want = 0, move.distance
        rows, cols, cells = self.rows, self.cols, self._cells
        while moved < want:                     # is_free, inlined: a call per cell costs more
            nr, nc = r + dr, c + dc
            if not (0 <= nr < rows and 0 <= nc < cols):
                break
            row = cells[nr]
            if row is None:
                row = cells[nr] = self.grid[nr].tolist()
            if row[nc]:
                break
            r, c = nr, nc
            moved += 1
        collision = moved < want
        self.position = (r, c)
        self.path_length += moved
        self.collisions += int(collision)
        return MoveOutcome(move=move, moved=moved, collision=collision,
                           position=self.position, reached_goal=self.position == self.goal)
