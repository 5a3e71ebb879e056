# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
LRTA* (Korf, 1990) with lookahead one on a 4-connected grid, Manhattan heuristic.

From the published description: in state s the agent looks at every
neighbour s' it can move to, f(s') = c(s, s') + h(s') with unit costs;
it sets h(s) to the minimum f (kept non-decreasing: max(h(s), min f), which
with the consistent Manhattan start values is the same as Korf's rule) and
moves to a neighbour with the minimum f, ties broken at random. h is the
agent's only memory and persists across trials; with an admissible h the
repeated trials converge to a shortest path (Korf's theorem).

The agent senses only its four neighbours (blocked or free, map edge counts as
blocked): the same contact information Bug2 and our planner get.
"""

from __future__ import annotations

from dataclasses import dataclass
import random

from bench.baselines import PathRun
import numpy as np

_DELTA = ((-1, 0), (1, 0), (0, -1), (0, 1))


@dataclass
class TrialResult(PathRun):
    """One trial: success, path in cells (including the start), how many h values rose."""

    updates: int = 0
    collisions: int = 0


class LRTAStar:
    """Learning real-time A*; h (a dict over cells) survives between trials."""

    def __init__(self, goal: tuple[int, int], seed: int = 0):
        self.goal = tuple(goal)
        self.h: dict[tuple[int, int], float] = {}
        self.rng = random.Random(seed)

    def heuristic(self, cell: tuple[int, int]) -> float:
        v = self.h.get(cell)
        if v is None:
            v = float(abs(cell[0] - self.goal[0]) + abs(cell[1] - self.goal[1]))
        return v

    def trial(self, grid: np.ndarray, start: tuple[int, int], max_steps: int | None = None
              ) -> TrialResult:
        """Run from start until the goal (or max_steps moves), learning h on the way."""
        grid = np.asarray(grid, dtype=bool)
        n, m = grid.shape
        cells = grid.tolist()
        if max_steps is None:
            max_steps = 50 * grid.size
        pos = tuple(start)
        path = [pos]
        updates = 0
        while pos != self.goal and len(path) - 1 < max_steps:
            best_f, best = None, []
            for dr, dc in _DELTA:
                r, c = pos[0] + dr, pos[1] + dc
                if not (0 <= r < n and 0 <= c < m) or cells[r][c]:
                    continue                         # sensed blocked
                f = 1.0 + self.heuristic((r, c))
                if best_f is None or f < best_f:
                    best_f, best = f, [(r, c)]
                elif f == best_f:
                    best.append((r, c))
            if best_f is None:
                return TrialResult(False, path, updates)   # boxed in
            if best_f > self.heuristic(pos):
                self.h[pos] = best_f
                updates += 1
            pos = best[0] if len(best) == 1 else self.rng.choice(best)
            path.append(pos)
        return TrialResult(pos == self.goal, path, updates)


def run_until_converged(grid: np.ndarray, start, goal, max_trials: int = 200, seed: int = 0
                        ) -> tuple[list[TrialResult], int | None]:
    """
    Repeat trials on one world until a trial changes no h value (converged).

    Returns the trials and the number of the first trial that changed nothing
    (its path is then a shortest one), or None if max_trials ran out.
    """
    agent = LRTAStar(goal, seed=seed)
    trials = []
    for k in range(1, max_trials + 1):
        t = agent.trial(grid, start)
        trials.append(t)
        if t.reached_goal and t.updates == 0:
            return trials, k
    return trials, None
