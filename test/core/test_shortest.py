# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The shortest-path yardstick (scipy over the grid graph) gives a plain BFS's lengths.

The reference is the pure-Python breadth-first search it replaced: on random grids of
every density, shapes 1x1 to 40x40 and random start and goal (free, blocked, equal,
unreachable), `shortest_path_length` and `bfs_distances` must give exactly its numbers.
"""

from __future__ import annotations

from collections import deque

from artplan_ros.core.shortest import bfs_distances, shortest_path_length
import numpy as np
import pytest


def ref_distances(free, source):
    """Plain breadth-first distances from `source` over True cells; -1 where unreachable."""
    n, m = free.shape
    dist = np.full((n, m), -1, dtype=np.int32)
    if not free[source]:
        return dist
    dist[source] = 0
    q = deque([source])
    while q:
        r, c = q.popleft()
        for rr, cc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if 0 <= rr < n and 0 <= cc < m and free[rr, cc] and dist[rr, cc] < 0:
                dist[rr, cc] = dist[r, c] + 1
                q.append((rr, cc))
    return dist


def cases(count=400, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        n, m = int(rng.integers(1, 41)), int(rng.integers(1, 41))
        grid = rng.random((n, m)) < rng.random() * 0.6
        a = (int(rng.integers(0, n)), int(rng.integers(0, m)))
        b = a if rng.random() < 0.05 else (int(rng.integers(0, n)), int(rng.integers(0, m)))
        yield grid, a, b


def test_lengths_and_fields_are_the_plain_bfs_ones():
    kinds = set()
    for grid, a, b in cases():
        want = ref_distances(~grid, a)
        got = bfs_distances(~grid, a)
        assert got.dtype == np.int32 and np.array_equal(got, want)
        length = shortest_path_length(grid, a, b)
        assert length == want[b]
        kinds.add('none' if length < 0 else 'zero' if length == 0 else 'path')
    assert kinds == {'none', 'zero', 'path'}


@pytest.mark.parametrize('wrong', [
    lambda grid, a, b: abs(a[0] - b[0]) + abs(a[1] - b[1]),             # ignores obstacles
    lambda grid, a, b: shortest_path_length(grid, a, b) + (grid.sum() % 2),
])
def test_the_comparison_catches_a_wrong_length(wrong):
    assert any(wrong(grid, a, b) != ref_distances(~grid, a)[b] for grid, a, b in cases(100))
