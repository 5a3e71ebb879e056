# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The shadowed ART's equations in numpy, for small networks before numba is loaded.

numba's import and its first kernel call cost a process 0.4-0.5 s of CPU; a network of
a few tens of neurons over a 13 x 13 frame answers a sample in numpy in tens of
microseconds. The same equations as art._run's shadowed kind and ccs's CCS, giving the
same labels, choices and weights (test/core/test_art_numpy.py checks both backends
against the reference implementation of test_art_reference.py):

- X* (step 4): structure() then shadow.dilated_levels: integers and the same level
  table as the compiled pass, so X* is bit-identical;
- T = |x* ^ W| / |x* v W| (eqs. 6-8) for every neuron at once, both sums sequential
  over the cells (np.cumsum, as the kernel's exact pass sums), so T is the kernel's
  bit for bit; the best resonating neuron (eq. 9, T >= rho, step 11), ties to the lower
  index (np.argmax's first maximum);
- a new neuron W = x* (step 12, eq. 10), or the winner's update (eqs. 11-14, or the
  text's w + beta (x* - w)), element by element as the kernel computes it;
- CCS (eqs. 3-5), S_p recomputed for the free samples at each step (ccs.relative_similarity),
  near-ties to the lexicographically first matrix (ccs.canonical_rank, numpy).

|W| and the block sums only feed the kernel's bounds: |W| is summed in any order here and
the block sums are marked stale (NaN), which the kernel recomputes when it needs them, so
a network may pass from one backend to the other at any call.

Which backend runs (`ShadowedART.backend`): 'numba' always the kernels, 'numpy' always
this module, 'auto' (the default) this module while numba's kernels are not loaded in this
process and the call is small: P samples against M = max(N, min(c_max, P)) neurons of d
cells, P * M * d at most AUTO_LIMIT for one sample (learn, classify: calls that repeat)
and at most AUTO_BATCH_LIMIT for a batch (fit, initiate, learn_many, classify_many: once);
the kernels otherwise (large networks, or once numba is loaded anyway). A loaded state's
sums (from_state) are set here unless the backend is 'numba', whatever the network's size.
"""

from __future__ import annotations

import numpy as np

from . import jit
from .ccs import _TIE, canonical_rank, density, relative_similarity
from .shadow import dilated_levels

BACKENDS = ('auto', 'numba', 'numpy')

#: 'auto': numpy for one-sample calls while N * d (neurons x cells) is at most this. Measured
#: (2026-12-17, the shared 2-core VM, load 3.6): a numpy classify costs 0.1 ms + ~8 ns per
#: neuron-cell (0.11 ms at 8 x 169, 0.7 ms at 256 x 169), a warm kernel 15-30 us, numba's
#: start 0.45 s of CPU: at the limit (~0.4 ms a call) numba pays off after ~1000 calls
AUTO_LIMIT = 1 << 15
#: 'auto': numpy for a batch while P * M * d is at most this (see the module). Measured as
#: AUTO_LIMIT, on the 134 training views (134 x 33 x 1521 = 6.7 M): initiate 51-64 ms, fit
#: 68-76 ms in numpy; the kernels 1.47 s for the first initiate (numba's start), 2-6 ms warm
AUTO_BATCH_LIMIT = 1 << 23


def uses_numpy(net, n_samples: int) -> bool:
    """Tell whether `net` (a ShadowedART) presents `n_samples` samples with this module."""
    backend = net.backend
    if backend == 'numpy':
        return True
    if backend == 'numba':
        return False
    if backend != 'auto':
        raise ValueError(f'ShadowedART backend must be one of {BACKENDS}, got {backend!r}')
    d = net._dim
    if d is None:
        frame = net.frame_shape()
        d = frame[0] * frame[1] if frame is not None else 0
    work = n_samples * max(net._N, min(net.c_max, n_samples)) * d
    return (work <= (AUTO_LIMIT if n_samples <= 1 else AUTO_BATCH_LIMIT)
            and not jit.loaded())


def shadow_rows(net, Xb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """
    Return (structures, X* rows (P, d)) of validated binary maps (_binary_maps' output).

    The values of art._structure_and_shadow's compiled pass, and its refusal of uint8
    values above 1 (which _binary_maps leaves to the pass).
    """
    if net.shadow_metric != 'euclidean' and Xb.size and Xb.view(np.uint8).max() > 1:
        raise ValueError('ShadowedART input must hold only 0 and 1')
    S = net.structure(Xb)
    P = S.shape[0]
    if net.shadow_metric == 'euclidean':
        return S, np.ascontiguousarray(net._shadow_of(S).reshape(P, -1))
    chess = net.shadow_metric == 'chessboard'
    Xs = np.empty((P, S.shape[1] * S.shape[2]), dtype=np.float64)
    for p in range(P):
        Xs[p] = net._table[dilated_levels(S[p], net.shadow_depth, chess)].ravel()
    return S, Xs


def prepare(net, X: np.ndarray) -> np.ndarray:
    """ShadowedART._prepare in numpy: X* rows of a batch of raw maps."""
    return shadow_rows(net, net._binary_maps(X))[1]


def choices(x: np.ndarray, W: np.ndarray) -> np.ndarray:
    """T_k = |x ^ W_k| / |x v W_k| (eqs. 6-8) for every row of W, sums left to right."""
    N, d = W.shape
    if d == 0:
        return np.ones(N)
    s_and = np.cumsum(np.minimum(x, W), axis=1)[:, -1]
    s_or = np.cumsum(np.maximum(x, W), axis=1)[:, -1]
    return np.divide(s_and, s_or, out=np.ones(N), where=s_or > 0.0)


def present(net, Xp: np.ndarray, learn: bool, order=None):
    """
    Return (labels, choices, new-class flags): _ARTBase._present for a ShadowedART in numpy.

    Presents the rows of Xp (or those of `order`, in that order) one by one (steps 9-14);
    every reported choice is the sequential sums' T (the kernel's exact_choice).
    """
    rows = np.arange(Xp.shape[0]) if order is None or len(order) == 0 else order
    net._check_dim(Xp.shape[1])
    P = len(rows)
    labels = np.empty(P, dtype=np.int64)
    chosen = np.empty(P, dtype=np.float64)
    news = np.zeros(P, dtype=np.bool_)
    rho, beta, printed = net.rho, net.beta, net.update == 'printed'
    for i, row in enumerate(rows):
        x = Xp[row]
        N = net._N
        t = choices(x, net._W[:N])
        ok = t >= rho                                      # step 11: T is also the match
        if ok.any():
            k = int(np.argmax(np.where(ok, t, -np.inf)))   # eq. 9, ties to the lower k
            labels[i], chosen[i] = k, t[k]
            if learn:
                _learn(net, k, x, beta, printed)
        elif not learn:
            labels[i], chosen[i] = -1, max(0.0, float(t.max())) if N else 0.0
        else:
            _new_neuron(net, x)
            labels[i], chosen[i], news[i] = N, 1.0, True
    if learn:
        net.n_samples += P
    return labels, chosen, news


def _learn(net, k: int, x: np.ndarray, beta: float, printed: bool) -> None:
    """Let the triggered neuron learn x (eqs. 11-14, or the text's reading) as the kernel does."""
    w = net._W[k]
    if printed:
        net._W[k] = np.where(x < w, (1.0 - beta) * (w - x),             # eq. 11
                             np.where((x > w) & (w > 0.0), (1.0 + beta) * (x - w),   # eq. 12
                                      np.where(x > w, beta * x, w)))     # eq. 13; 14: same
    else:
        net._W[k] = w + beta * (x - w)                    # text reading of eqs. 11-14
    net._wsum[k] = net._W[k].sum()                        # |W| only bounds T: any order
    net._WB[k, 0] = np.nan                                # block sums stale (the kernel's way)
    net._counts[k] += 1


def _new_neuron(net, x: np.ndarray) -> None:
    """Step 12 + eq. 10: a new output neuron with W = x*."""
    N = net._N
    if N == net._W.shape[0]:
        net._alloc(net._dim, 2 * max(N, 1))
    net._W[N] = x
    net._wsum[N] = x.sum()
    net._WB[N, 0] = np.nan
    net._counts[N] = 1
    net._N = N + 1


def restore_sums(net, n: int) -> None:
    """|W| of the first n neurons (any order: a bound) and their block sums marked stale."""
    net._wsum[:n] = net._W[:n].sum(axis=1)
    net._WB[:n, 0] = np.nan


def _pick(values: np.ndarray, rank: np.ndarray, lowest: bool, among: np.ndarray) -> int:
    """ccs._pick over the indices `among`: the best value, near-ties to the lowest rank."""
    v = values[among]
    finite = np.isfinite(v)
    if finite.any():
        best = v[finite].min() if lowest else v[finite].max()
        ok = finite & (np.abs(v - best) <= _TIE * max(1.0, abs(best)))
    else:
        ok = ~np.isnan(v)
    cand = among[ok]
    return int(cand[np.argmin(rank[cand])])


def seek_cluster_centres(S: np.ndarray, Xs: np.ndarray, c_max: int, first: str = 'min',
                         dn: np.ndarray | None = None) -> np.ndarray:
    """ccs.seek_cluster_centres in numpy (eqs. 3-5): the centres' indices in their order."""
    P = S.shape[0]
    if P == 0:
        return np.zeros(0, dtype=np.int64)
    rank, group = canonical_rank(S)
    dn = density(S) if dn is None else dn                              # eq. 3
    centres = [_pick(dn, rank, first == 'min', np.arange(P))]
    xs = Xs.reshape(P, -1)
    free = group != group[centres[0]]
    while len(centres) < min(int(c_max), P) and free.any():
        idx = np.flatnonzero(free)
        s = np.full(P, np.inf)
        s[idx] = relative_similarity(xs[idx], xs[centres])             # eq. 4
        p = _pick(s, rank, True, idx)                                  # eq. 5
        centres.append(p)
        free &= group != group[p]                  # X*_p != Y_l: identical ones excluded
    return np.array(centres, dtype=np.int64)


def initiate(net, Xb: np.ndarray) -> np.ndarray:
    """ShadowedART._initiate's steps 2-7 in numpy; returns every X* row (for step 8)."""
    S, Xs = shadow_rows(net, Xb)
    net.centres_ = seek_cluster_centres(S, Xs, net.c_max, net.first_centre)   # steps 3-6
    net._check_dim(Xs.shape[1])
    net.reset(len(net.centres_) + Xb.shape[0])
    present(net, Xs, True, order=net.centres_)                                 # step 7
    return Xs
