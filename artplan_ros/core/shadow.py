# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The shadowed hidden layer X -> X* (paper, sec. 3.2.2, step 4 and Figure 4).

Obstacle cells keep the value 1; a free cell whose distance to the nearest
obstacle is d (1 <= d <= depth) gets the shadow intensity decay**d, so the
shadow falls with distance and is `depth` levels deep; farther cells stay 0.
The binary input becomes an analogue matrix. See docs/paper-readings.md.
"""

from __future__ import annotations

import functools

import numpy as np

from .jit import njit

METRICS = ('chessboard', 'taxicab', 'euclidean')


def check_shadow_params(depth: int, decay: float, metric: str = 'chessboard') -> None:
    """Raise ValueError unless depth >= 0 is an integer, 0 < decay < 1 and metric is known."""
    if isinstance(depth, bool) or int(depth) != depth or depth < 0:
        raise ValueError(f'shadow_depth must be an integer >= 0, got {depth!r}')
    if not (0.0 < float(decay) < 1.0):
        raise ValueError(f'shadow_decay must be in (0, 1), got {decay!r}')
    if metric not in METRICS:
        raise ValueError(f'shadow metric must be one of {METRICS}, got {metric!r}')


def _distance(free: np.ndarray, metric: str) -> np.ndarray:
    """Distance of every cell of one 2-D map to the nearest obstacle (0 on obstacles)."""
    from scipy import ndimage           # here: its import costs every node start 0.2 s

    if metric == 'euclidean':
        return ndimage.distance_transform_edt(free)
    return ndimage.distance_transform_cdt(free, metric=metric).astype(np.float64)


@njit(cache=True, nogil=True)
def ring_levels(ob, depth, chess, out):
    """
    Write the capped distance of every cell to the nearest obstacle.

    out[r, c] = min(distance to the nearest obstacle of the (n, m) map `ob`, depth + 1):
    chessboard (8-neighbour) or taxicab (4-neighbour) distance, outside the map free. Two
    raster passes (Rosenfeld & Pfaltz 1966), exact for these two metrics; the levels are
    small integers, so there is no rounding anywhere.
    """
    n, m = ob.shape
    cap = depth + 1
    for r in range(n):                    # forward: neighbours above and to the left
        for c in range(m):
            if ob[r, c]:
                out[r, c] = 0
                continue
            v = cap
            if r > 0:
                v = min(v, out[r - 1, c] + 1)
                if chess:
                    if c > 0:
                        v = min(v, out[r - 1, c - 1] + 1)
                    if c < m - 1:
                        v = min(v, out[r - 1, c + 1] + 1)
            if c > 0:
                v = min(v, out[r, c - 1] + 1)
            out[r, c] = v
    for r in range(n - 1, -1, -1):        # backward: neighbours below and to the right
        for c in range(m - 1, -1, -1):
            v = out[r, c]
            if v == 0:
                continue
            if r < n - 1:
                v = min(v, out[r + 1, c] + 1)
                if chess:
                    if c < m - 1:
                        v = min(v, out[r + 1, c + 1] + 1)
                    if c > 0:
                        v = min(v, out[r + 1, c - 1] + 1)
            if c < m - 1:
                v = min(v, out[r, c + 1] + 1)
            out[r, c] = v


def dilated_levels(ob: np.ndarray, depth: int, chess: bool) -> np.ndarray:
    """
    Return ring_levels(ob, depth, chess) computed with numpy, without a compiled kernel.

    The cells within distance k of an obstacle are the obstacles dilated k times by one
    cell (3 x 3 square: chessboard, cross: taxicab), outside the map free; a cell's level
    is the first k that reaches it, depth + 1 beyond. Boolean and integer operations only,
    so the levels are ring_levels' exactly. For the first sample of an empty network
    (art.ShadowedART), which a program answers before numba's kernels are loaded.
    """
    reach = np.asarray(ob, dtype=bool)
    n, m = reach.shape
    level = np.full((n, m), depth + 1, dtype=np.int64)
    p = np.zeros((n + 2, m + 2), dtype=bool)    # the reached cells inside a free border
    q = np.zeros((n + 2, m), dtype=bool)        # (chessboard) their row runs, same border
    p[1:-1, 1:-1] = reach
    for k in range(depth + 1):                  # level = depth + 1 - (levels k reaching it)
        level -= p[1:-1, 1:-1]
        if k == depth:
            break
        row = p[1:-1, :-2] | p[1:-1, 1:-1] | p[1:-1, 2:]
        if chess:                               # 3 x 3 square: the row runs, then columns
            q[1:-1] = row
            p[1:-1, 1:-1] = q[:-2] | q[1:-1] | q[2:]
        else:                                   # cross: the row run and the column's cells
            p[1:-1, 1:-1] = row | p[:-2, 1:-1] | p[2:, 1:-1]
    return level


@njit(cache=True, nogil=True)
def _stack_levels(maps, depth, chess, out):
    for p in range(maps.shape[0]):
        ring_levels(maps[p], depth, chess, out[p])


def level_table(depth: int, decay: float) -> np.ndarray:
    """X* value of each level: decay**d for d = 0..depth, then 0 beyond the shadow."""
    return _level_table(int(depth), float(decay)).copy()


@functools.lru_cache(maxsize=64)
def _level_table(depth: int, decay: float) -> np.ndarray:
    levels = np.power(decay, np.arange(depth + 1, dtype=np.float64))
    return np.append(levels, 0.0)


def shadow_transform(x: np.ndarray, depth: int = 2, decay: float = 0.5,
                     metric: str = 'chessboard') -> np.ndarray:
    """
    X -> X* for one (n, m) map or a batch (P, n, m); returns float64 in [0, 1].

    Intensity at distance d from the nearest obstacle is decay**d for d <= depth
    (1 on the obstacle itself). A map without obstacles maps to zeros.

    Chessboard and taxicab: a compiled two-pass distance transform per map
    (ring_levels), level d being the cells at integer distance exactly d, as
    scipy's distance_transform_cdt gives them. Euclidean: one
    distance_transform_edt per map.
    """
    check_shadow_params(depth, decay, metric)
    x = np.asarray(x)
    if x.ndim not in (2, 3):
        raise ValueError(
            f'shadow_transform needs an (n, m) or (P, n, m) array, got shape {x.shape}')
    obstacle = x.astype(bool, copy=False)
    if depth == 0:
        return obstacle.astype(np.float64)
    maps = obstacle.reshape((-1,) + obstacle.shape[-2:])
    if metric == 'euclidean':
        out = np.zeros(maps.shape, dtype=np.float64)
        for p in range(maps.shape[0]):    # one distance transform per map (planes are independent)
            ob = maps[p]
            if not ob.any():
                continue
            d = _distance(~ob, metric)
            near = d <= depth
            out[p][near] = np.power(decay, d[near])
        return out.reshape(x.shape)
    level = np.empty(maps.shape, dtype=np.int64)
    _stack_levels(maps, int(depth), metric == 'chessboard', level)
    return level_table(depth, decay)[level].reshape(x.shape)
