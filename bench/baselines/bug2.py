# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Bug2 (Lumelsky & Stepanov, 1987) on a 4-connected grid with a front/left/right contact sensor.

From the published description: the M-line joins start and goal. The robot
moves along the M-line towards the goal until its sensor reports an obstacle
ahead (a hit point H). It then follows the obstacle boundary (here: keeping it
on the right hand) until it meets the M-line again at a point closer to the
goal than H (a leave point); there it leaves the boundary and resumes the
M-line, where an obstacle straight ahead is a new hit point. If it comes back to H (same cell, same
heading) without leaving, the goal is unreachable.

The robot knows only its pose, the goal and, at each cell, the three flags of
the contact sensor: obstacle or map edge directly in front, left or right of
its heading. Turning in place is free; every move is one cell. Collisions never
happen (the sensor is read before each move).
"""

from __future__ import annotations

from dataclasses import dataclass

from bench.baselines import PathRun
import numpy as np

# headings: 0 north (row - 1), 1 east, 2 south, 3 west
_DELTA = ((-1, 0), (0, 1), (1, 0), (0, -1))


def m_line(start: tuple[int, int], goal: tuple[int, int]) -> list[tuple[int, int]]:
    """4-connected raster of the straight segment start -> goal (every cell it passes)."""
    (r0, c0), (r1, c1) = start, goal
    dr, dc = r1 - r0, c1 - c0
    n = abs(dr) + abs(dc)
    cells = [(r0, c0)]
    r, c = r0, c0
    sr, sc = (1 if dr > 0 else -1), (1 if dc > 0 else -1)
    # step along the axis whose next crossing of the ideal line comes first
    ir = ic = 0
    for _ in range(n):
        # parameter t at which the line crosses the next row / column boundary
        tr = (ir + 0.5) / abs(dr) if dr else float('inf')
        tc = (ic + 0.5) / abs(dc) if dc else float('inf')
        if tr <= tc:
            r += sr
            ir += 1
        else:
            c += sc
            ic += 1
        cells.append((r, c))
    return cells


@dataclass
class Bug2Result(PathRun):
    """One run: success, path in cells (including the start), why it stopped, collisions."""

    stop_reason: str = ''
    collisions: int = 0


class ContactSensor:
    """Front/left/right flags relative to a heading: True = obstacle or edge in the next cell."""

    def __init__(self, grid: np.ndarray):
        self.grid = np.asarray(grid, dtype=bool)
        self.rows, self.cols = self.grid.shape

    def blocked(self, pos: tuple[int, int], heading: int) -> bool:
        dr, dc = _DELTA[heading % 4]
        r, c = pos[0] + dr, pos[1] + dc
        return not (0 <= r < self.rows and 0 <= c < self.cols) or bool(self.grid[r, c])

    def read(self, pos: tuple[int, int], heading: int) -> tuple[bool, bool, bool]:
        """(front, left, right)."""
        return (self.blocked(pos, heading), self.blocked(pos, heading - 1),
                self.blocked(pos, heading + 1))


def _heading_to(a: tuple[int, int], b: tuple[int, int]) -> int:
    return _DELTA.index((b[0] - a[0], b[1] - a[1]))


def bug2(grid: np.ndarray, start: tuple[int, int], goal: tuple[int, int],
         max_steps: int | None = None) -> Bug2Result:
    """Run Bug2 from start to goal; stops at the goal, at an unreachable verdict or max_steps."""
    grid = np.asarray(grid, dtype=bool)
    sensor = ContactSensor(grid)
    line = m_line(tuple(start), tuple(goal))
    index = {cell: i for i, cell in enumerate(line)}
    if max_steps is None:
        max_steps = 4 * grid.size
    pos = tuple(start)
    path = [pos]
    i = 0                      # index of pos on the M-line while on it
    heading = _heading_to(line[0], line[1]) if len(line) > 1 else 0
    following = False
    hit_i = -1
    hit_state = None
    while len(path) - 1 < max_steps:
        if pos == tuple(goal):
            return Bug2Result(True, path, 'goal')
        if not following:
            heading = _heading_to(pos, line[i + 1])
            front, _, _ = sensor.read(pos, heading)
            if not front:
                pos = line[i + 1]
                i += 1
                path.append(pos)
                continue
            # hit point: turn left so the obstacle is on the right hand
            following = True
            hit_i = i
            heading = (heading - 1) % 4
            hit_state = None
        # boundary following, right-hand rule: prefer right, then front, left, back
        for turn in (1, 0, -1, 2):
            h = (heading + turn) % 4
            if not sensor.blocked(pos, h):
                heading = h
                break
        else:
            return Bug2Result(False, path, 'enclosed')
        state = (pos, heading)
        if hit_state is None:
            hit_state = state
        elif state == hit_state:
            return Bug2Result(False, path, 'returned to hit point')
        dr, dc = _DELTA[heading]
        pos = (pos[0] + dr, pos[1] + dc)
        path.append(pos)
        # leave point: on the M-line, closer to the goal than H. The robot leaves there
        # whatever lies ahead; an obstacle right there is a new hit point, nearer the goal
        # (step 1 of the published algorithm). Leaving only where the way ahead was free
        # followed the old obstacle on and came back to H between two obstacles one cell
        # apart: a false 'unreachable' on a solvable world.
        j = index.get(pos)
        if j is not None and j > hit_i:
            if pos == tuple(goal):
                return Bug2Result(True, path, 'goal')
            following = False
            i = j
    return Bug2Result(False, path, 'step budget')
