"""Cluster-centre seeking, the initiation phase of the modified fuzzy ART (sec. 3.2.2, eqs. 3-5).

The first centre is the matrix of minimum density (eq. 3; the text after it
says maximum, available as ``first="max"``); each next centre is the matrix of
minimum relative similarity S_p to the centres found so far (eqs. 4-5), until
C_max centres exist or no candidate remains. Ties are broken by the
lexicographic order of the binary matrices, never by their position in the
input, so the centres do not depend on the order of the samples.
"""

from __future__ import annotations

import numpy as np

_TIE = 1e-12   # relative tolerance under which two S_p (or densities) count as equal


def density(X: np.ndarray) -> np.ndarray:
    """dn_p = sum_ij x_p,ij, the number of obstacle cells of each matrix (eq. 3)."""
    X = np.asarray(X)
    return X.reshape(X.shape[0], -1).sum(axis=1, dtype=np.float64)


def relative_similarity(Xs: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """S_p = sum_l sum_ij x*_p,ij y_l,ij / (C sum_ij x*_p,ij) (eq. 4) for every row of Xs.

    Xs: (P, ...) shadowed matrices, centres: (C, ...) centre matrices Y_l.
    A matrix with no mass (all zeros) gets S_p = +inf (it is never a most distinct sample).
    """
    P = Xs.shape[0]
    xs = Xs.reshape(P, -1)
    ysum = np.asarray(centres).reshape(len(centres), -1).sum(axis=0)
    C = len(centres)
    mass = xs.sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (xs @ ysum) / (C * mass)
    s[mass == 0] = np.inf
    return s


def canonical_rank(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rank, group): lexicographic rank of each binary matrix and an id shared by identical ones."""
    P = X.shape[0]
    packed = np.packbits(np.asarray(X).reshape(P, -1).astype(bool), axis=1)
    _, first, group = np.unique(packed, axis=0, return_index=True, return_inverse=True)
    group = group.reshape(-1)
    order = np.lexsort((np.arange(P), group))   # identical matrices share a group; groups are sorted
    rank = np.empty(P, dtype=np.int64)
    rank[order] = np.arange(P)
    return rank, group


def _pick(values: np.ndarray, rank: np.ndarray, mode: str) -> int:
    """Index of the min (or max) value; near-ties go to the lexicographically first matrix."""
    finite = np.isfinite(values)
    if not finite.any():
        cand = np.flatnonzero(~np.isnan(values))
    else:
        best = values[finite].min() if mode == "min" else values[finite].max()
        tol = _TIE * max(1.0, abs(best))
        close = np.abs(values - best) <= tol
        cand = np.flatnonzero(close & finite)
    return int(cand[np.argmin(rank[cand])])


def seek_cluster_centres(X: np.ndarray, Xs: np.ndarray, c_max: int,
                         first: str = "min") -> np.ndarray:
    """Indices of the cluster centres in the order they were found (eqs. 3-5).

    X: (P, n, m) binary matrices, Xs: their shadowed versions X* (step 4).
    Matrices identical to a centre are excluded (X*_p != Y_l, eq. 4).
    """
    if first not in ("min", "max"):
        raise ValueError(f"first centre must be 'min' or 'max' density, got {first!r}")
    if int(c_max) < 1:
        raise ValueError(f"c_max must be >= 1, got {c_max!r}")
    P = X.shape[0]
    if P == 0:
        return np.zeros(0, dtype=np.int64)
    rank, group = canonical_rank(X)
    dn = density(X)                                   # eq. 3
    centres = [_pick(dn, rank, first)]
    free = group != group[centres[0]]
    xs = Xs.reshape(P, -1)
    ysum = xs[centres[0]].astype(np.float64).copy()
    mass = xs.sum(axis=1)
    dots = xs @ ysum
    while len(centres) < min(int(c_max), P) and free.any():
        C = len(centres)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = dots / (C * mass)                     # eq. 4, incremental sum over the centres
        s[mass == 0] = np.inf
        s[~free] = np.nan                             # X*_p != Y_l
        p = _pick(s, rank, "min")                     # eq. 5: S_min
        centres.append(p)
        free &= group != group[p]
        dots += xs @ xs[p]
        ysum += xs[p]
    return np.asarray(centres, dtype=np.int64)
