# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Breadth-first shortest 4-connected path: the yardstick for path quality."""

from __future__ import annotations

from collections import deque

import numpy as np


def bfs_distances(free: np.ndarray, source: tuple[int, int]) -> np.ndarray:
    """Step from `source` to every cell over True cells of `free`; -1 where unreachable."""
    n, m = free.shape
    dist = np.full((n, m), -1, dtype=np.int32)
    if not free[source]:
        return dist
    fl = free.tolist()
    dl = dist.tolist()
    dl[source[0]][source[1]] = 0
    q = deque([source])
    while q:
        r, c = q.popleft()
        d = dl[r][c] + 1
        for rr, cc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if 0 <= rr < n and 0 <= cc < m and fl[rr][cc] and dl[rr][cc] < 0:
                dl[rr][cc] = d
                q.append((rr, cc))
    return np.array(dl, dtype=np.int32)


def shortest_path_length(grid: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> int:
    """Length in cells of the shortest 4-connected path avoiding obstacles; -1 if none."""
    free = ~np.asarray(grid, dtype=bool)
    return int(bfs_distances(free, tuple(start))[tuple(goal)])
