"""The shadowed hidden layer X -> X* (paper, sec. 3.2.2, step 4 and Figure 4).

Obstacle cells keep the value 1; a free cell whose distance to the nearest
obstacle is d (1 <= d <= depth) gets the shadow intensity decay**d, so the
shadow falls with distance and is `depth` levels deep; farther cells stay 0.
The binary input becomes an analogue matrix. See docs/paper-readings.md.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

METRICS = ("chessboard", "taxicab", "euclidean")


def check_shadow_params(depth: int, decay: float, metric: str = "chessboard") -> None:
    """Raise ValueError unless depth >= 0 is an integer, 0 < decay < 1 and metric is known."""
    if isinstance(depth, bool) or int(depth) != depth or depth < 0:
        raise ValueError(f"shadow_depth must be an integer >= 0, got {depth!r}")
    if not (0.0 < float(decay) < 1.0):
        raise ValueError(f"shadow_decay must be in (0, 1), got {decay!r}")
    if metric not in METRICS:
        raise ValueError(f"shadow metric must be one of {METRICS}, got {metric!r}")


def _distance(free: np.ndarray, metric: str) -> np.ndarray:
    """Distance of every cell of one 2-D map to the nearest obstacle (0 on obstacles)."""
    if metric == "euclidean":
        return ndimage.distance_transform_edt(free)
    return ndimage.distance_transform_cdt(free, metric=metric).astype(np.float64)


def _grow(reached: np.ndarray, metric: str) -> np.ndarray:
    """One in-plane dilation of a (P, n, m) boolean stack (planes never mix): by the
    3x3 square (chessboard) or the 4-neighbour cross (taxicab); outside the map is free."""
    up = np.zeros_like(reached)
    up[:, :-1] = reached[:, 1:]
    down = np.zeros_like(reached)
    down[:, 1:] = reached[:, :-1]
    col = reached | up | down                 # vertical neighbours (and the cell itself)
    src = col if metric == "chessboard" else reached
    out = col.copy()
    out[:, :, :-1] |= src[:, :, 1:]
    out[:, :, 1:] |= src[:, :, :-1]
    return out


def shadow_transform(x: np.ndarray, depth: int = 2, decay: float = 0.5,
                     metric: str = "chessboard") -> np.ndarray:
    """X -> X* for one (n, m) map or a batch (P, n, m); returns float64 in [0, 1].

    Intensity at distance d from the nearest obstacle is decay**d for d <= depth
    (1 on the obstacle itself). A map without obstacles maps to zeros.

    Chessboard and taxicab: the whole stack at once, level d is the ring added
    by the d-th in-plane dilation of the obstacles (the cells at integer distance
    exactly d, as scipy's distance_transform_cdt gives them). Euclidean: one
    distance_transform_edt per map.
    """
    check_shadow_params(depth, decay, metric)
    x = np.asarray(x)
    if x.ndim not in (2, 3):
        raise ValueError(f"shadow_transform needs an (n, m) or (P, n, m) array, got shape {x.shape}")
    obstacle = x.astype(bool, copy=False)
    if depth == 0:
        return obstacle.astype(np.float64)
    maps = obstacle.reshape((-1,) + obstacle.shape[-2:])
    if metric == "euclidean":
        out = np.zeros(maps.shape, dtype=np.float64)
        for p in range(maps.shape[0]):    # one distance transform per map (planes are independent)
            ob = maps[p]
            if not ob.any():
                continue
            d = _distance(~ob, metric)
            near = d <= depth
            out[p][near] = np.power(decay, d[near])
        return out.reshape(x.shape)
    levels = np.power(float(decay), np.arange(depth + 1, dtype=np.float64))   # decay**d, d = 0..depth
    # level index per cell: 0 = obstacle, d = ring d, depth + 1 = beyond the shadow
    level = np.where(maps, 0, depth + 1).astype(np.uint8)
    reached = maps
    for d in range(1, depth + 1):
        grown = _grow(reached, metric)
        level[grown & ~reached] = d
        reached = grown
    out = np.append(levels, 0.0)[level]
    return out.reshape(x.shape)
