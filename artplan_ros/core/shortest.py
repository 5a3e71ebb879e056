# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Breadth-first shortest 4-connected path: the yardstick for path quality.

scipy is imported at the first search, not with the module (0.15-0.3 s, most of a world
node's or a CLI's imports); `warm_up()` imports it ahead, off the critical path. A
scenario's length is a function of its grid, start and goal, so the lengths found are
kept per version of the code (`kept_lengths`, `keep_lengths`, `lengths_of`: one table in
code_cache.py): a program that runs known scenarios again neither imports scipy's graph
routines nor searches the maps.
"""

from __future__ import annotations

import numpy as np


def warm_up() -> None:
    """Import scipy's graph routines now (the first search would otherwise)."""
    import scipy.sparse.csgraph  # noqa: F401


def _grid_graph(free: np.ndarray):
    """
    Return the 4-connected graph of the free cells, both ways, and the cell numbers.

    Built straight in CSR form (row-major cells, up to four neighbours each: up, left,
    right, down), so no sort of an edge list is needed.
    """
    from scipy.sparse import csr_array

    n, m = free.shape
    ok = np.zeros((n, m, 4), dtype=bool)
    ok[1:, :, 0] = free[1:] & free[:-1]            # the cell above is free too
    ok[:, 1:, 1] = free[:, 1:] & free[:, :-1]      # the cell on the left
    ok[:, :-1, 2] = ok[:, 1:, 1]                   # the cell on the right
    ok[:-1, :, 3] = ok[1:, :, 0]                   # the cell below
    cell = np.arange(n * m, dtype=np.int32).reshape(n, m)
    indices = (cell[:, :, None] + np.array([-m, -1, 1, m], dtype=np.int32))[ok]
    indptr = np.zeros(n * m + 1, dtype=np.int32)
    np.cumsum(ok.sum(axis=2, dtype=np.int32).reshape(-1), out=indptr[1:])
    graph = csr_array((np.ones(indices.size, dtype=np.int8), indices, indptr),
                      shape=(n * m, n * m))
    return graph, cell


def bfs_distances(free: np.ndarray, source: tuple[int, int]) -> np.ndarray:
    """
    Return the steps from `source` to every cell over True cells of `free`; -1 where unreachable.

    scipy's compiled unweighted shortest path on the grid graph of the free cells: the
    breadth-first distances without a Python step per cell.
    """
    from scipy.sparse.csgraph import dijkstra

    free = np.asarray(free, dtype=bool)
    dist = np.full(free.shape, -1, dtype=np.int32)
    if not free[source]:
        return dist
    graph, cell = _grid_graph(free)
    steps = dijkstra(graph, directed=True, indices=int(cell[source]), unweighted=True)
    reached = np.isfinite(steps)
    dist.reshape(-1)[reached] = steps[reached]
    return dist


def shortest_path_length(grid: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> int:
    """
    Return the length in cells of the shortest 4-connected path avoiding obstacles; -1 if none.

    A breadth-first search from the start in scipy (compiled, over the map's grid graph),
    then the goal's predecessors counted back to the start: a breadth-first tree's depth
    is the breadth-first distance (a 384x384 map in milliseconds instead of a Python step
    per cell, tenths of a second).
    """
    from scipy.sparse.csgraph import breadth_first_order

    free = ~np.asarray(grid, dtype=bool)
    start, goal = tuple(start), tuple(goal)
    if not (free[start] and free[goal]):
        return -1
    graph, cell = _grid_graph(free)
    s, g = int(cell[start]), int(cell[goal])
    _, pred = breadth_first_order(graph, s, directed=True, return_predecessors=True)
    steps = 0
    while g != s:
        g = int(pred[g])
        if g < 0:                                  # not reached from the start
            return -1
        steps += 1
    return steps


#: the code_cache table of shortest path lengths by scenario_digest
_TABLE = 'shortest-lengths'


def scenario_digest(scenario) -> str:
    """Return a digest of what a scenario's shortest path depends on: its grid, start and goal."""
    import hashlib

    grid = np.ascontiguousarray(scenario.grid, dtype=np.uint8)
    head = f'{grid.shape} {tuple(scenario.start)} {tuple(scenario.goal)}'.encode()
    return hashlib.sha1(head + grid.tobytes()).hexdigest()


def kept_lengths(scenarios) -> list[int | None]:
    """Return each scenario's kept shortest path length (None: not kept), searching nothing."""
    from ..code_cache import table

    kept = table(_TABLE)
    found = [kept.get(scenario_digest(s)) for s in scenarios]
    return [int(n) if isinstance(n, int) else None for n in found]


def keep_lengths(scenarios, lengths) -> None:
    """Keep the scenarios' shortest path lengths (as shortest_path_length found them)."""
    from ..code_cache import add_to_table

    add_to_table(_TABLE, {scenario_digest(s): int(n) for s, n in zip(scenarios, lengths)
                          if n is not None})


def lengths_of(scenarios) -> list[int]:
    """Return the scenarios' shortest path lengths: kept ones, the others searched and kept."""
    lengths = kept_lengths(scenarios)
    missing = [i for i, n in enumerate(lengths) if n is None]
    for i in missing:
        s = scenarios[i]
        lengths[i] = shortest_path_length(s.grid, s.start, s.goal)
    if missing:
        keep_lengths([scenarios[i] for i in missing], [lengths[i] for i in missing])
    return lengths
