# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
ART networks for the structural assignment problem (paper, sec. 3.2).

- ``ShadowedART``: the paper's modified fuzzy ART with shadowed hidden layer
  (sec. 3.2.2, steps 1-16, eqs. 3-14): CCS initiation, training, working mode.
- ``FuzzyART``: standard fuzzy ART (Carpenter, Grossberg & Rosen 1991) on
  complement-coded input; gives exactly the labels of artlib's FuzzyART.
- ``ART1``: binary ART1 with fast learning (Carpenter & Grossberg 1987).

All three share ``_ARTBase``: weights live in one preallocated (capacity, d)
array grown by doubling; one compiled kernel scores every output neuron and
learns a whole batch of samples, so a sample costs O(N * d). Readings of the
paper are recorded in docs/paper-readings.md.
"""

from __future__ import annotations

import math

import numpy as np

from . import art_numpy
from .ccs import density, rank_of_bit_rows, row_spans, seek_cluster_centres, seek_compiled
from .jit import njit
from .shadow import (check_shadow_params, dilated_levels, level_table, ring_levels,
                     shadow_transform)
from .types import Recognition

STATE_FORMAT = 'artplan_ros.art'
STATE_VERSION = 1

_FUZZY, _ART1, _SHADOWED = 0, 1, 2
_UPDATES = ('text', 'printed')
_POLARITIES = ('minority', 'obstacle')
_REGISTRATIONS = ('none', 'centroid')

#: Beyond the paper: the ShadowedART keywords under which every claim of sec. 3.2 holds on
#: the default data, translation and rotation included (docs/paper-readings.md, part 2).
#: Same as config/recognizer-registered.yaml. The defaults stay the paper's reading.
REGISTERED_PARAMS = {'registration': 'centroid', 'rho': 0.65, 'beta': 0.003,
                     'shadow_depth': 6, 'shadow_decay': 0.85}

#: The paper's reading: ShadowedART's constructor defaults, named (config/recognizer-paper.yaml).
PAPER_PARAMS = {'registration': 'none', 'rho': 0.5, 'beta': 0.03, 'c_max': 256,
                'shadow_depth': 3, 'shadow_decay': 0.6}

#: The robot's recognizer: what the nodes declare, config/artplan.yaml holds, the experiment
#: and `artplan cluster --mode shadowed` use. Chosen for generalisation (issue 13) on the
#: training structures and on held-out random sets (generator seeds 500-504), never on a
#: test set; with the 7-column structure view (core.vision.VIEW_DEFAULTS). CCS initiates the
#: network with at most c_max = 33 (a quarter of the 134 training samples) centres.
#: docs/paper-readings.md (part 2) has the reasons, BENCHMARKS.md the trade-off table.
#: The constructor's own defaults stay the paper's reading (config/recognizer-paper.yaml).
RECOGNIZER_DEFAULTS = {'registration': 'centroid', 'rho': 0.7, 'beta': 0.03, 'c_max': 33,
                       'shadow_depth': 4, 'shadow_decay': 0.85}


_SAFE = 1.0 + 1e-9   # a bound is inflated by this before it may rule a neuron out (rounding)
# block bounds only from this many neurons on (below, they cost more than they save)
_MIN_BOUNDED = 4
#: block layouts (blk, bcell, bptr, cgrp) by (class, d, input shape, registration); never written
_LAYOUTS: dict = {}
_NO_ORDER = np.zeros(0, dtype=np.int64)   # _run: present every row in turn
_NO_SPANS = np.zeros((0, 2), dtype=np.int64)   # _run: find each row's span itself
_NO_HINTS = np.zeros(0, dtype=np.int64)   # _run: score the neurons in order
_NO_NORMS = np.zeros(0, dtype=np.float64)  # _run: sum each row's |x*| itself
_NO_BLOCKS = np.zeros((0, 1), dtype=np.float64)   # _structure_and_shadow: no block sums
_NO_KEYS = np.zeros((0, 1), dtype=np.uint64)      # _structure_and_blocks: no bit rows
_RESUM = 64      # text rule: block sums updated linearly, summed afresh every _RESUM updates


@njit(cache=True, nogil=True)
def _run(kind, X, start, W, wsum, WB, bcell, bptr, cgrp, counts, N, alpha, rho, beta, printed,
         learn, labels, choices, news, exact_choice, XB, order, XS, hints, XN):
    """
    Present X[start:] one by one; returns (next sample, N). Stops early when W is full.

    kind 0 fuzzy ART: T = |I^w| / (alpha + |w|), match |I^w| / (d/2) >= rho,
      w <- beta (I^w) + (1 - beta) w, new w = I (fast commit).
    kind 1 ART1: T = L |I^w| / (L - 1 + |w|) (alpha holds L), match |I^w| / |I| >= rho,
      w <- I^w, new w = I.
    kind 2 shadowed ART: T = |X*^W| / |X*vW| (eqs. 6-8) is choice and match (step 11),
      new W = X* (eq. 10), update eqs. 11-14 (printed) or w <- w + beta (x* - w) (text).
    Sums run sequentially over the cells, as artlib's numba kernels do.

    Exact pruning (the labels, choices and weights are those of scoring every neuron):
    block b holds the cells bcell[bptr[b]:bptr[b + 1]] and WB[k] holds neuron k's block sums.
    Per block, sum min(x, w) <= min(sum x, sum w) and sum max(x, w) >= max(sum x, sum w), so the
    block sums bound |x^w| (fuzzy ART) and the Jaccard T (shadowed ART; first by the
    masses alone) from above. A neuron is skipped only when its bound, inflated by
    _SAFE, shows it can neither resonate nor beat the best resonating neuron so far
    (and, when nothing resonates and the best T is reported, not raise that T).
    Cells where the input is 0 add exactly 0 to |x^w| and are skipped there.
    Two levels of blocks: WB[k, :nbf] are the fine blocks' sums, WB[k, nbf:] those of coarse
    blocks (fine block b lies in coarse block cgrp[b]); the cheap coarse bound is tried first.

    Shadowed ART, fast first pass: T is scored with reassociated (SIMD) sums, which differ
    from the sequential ones by at most _tie_margin (a rigorous rounding bound). Every
    decision is taken only when it holds beyond that margin (T against rho, the best T
    against each other T); otherwise the sample is presented again with the sequential sums,
    so labels and weights are exactly those of the sequential kernel. With exact_choice, the
    reported choice of the winner is its sequential T (a classify with no resonance reruns).
    XB: the block sums of X's rows if the caller has them, else (0, nb) (computed here).
    order: the rows of X to present, in this order (empty: all of them; labels[i] is the
    i-th presented sample's).
    XS (shadowed ART): each row's span [start, stop) from its first to its last non-zero
    cell, if the caller has them, else (0, 2) (found here); outside it x = 0 adds exactly 0
    to |x ^ w|, so the fast pass sums the minima over the span alone.
    hints (shadowed ART): per row of X, a neuron to score first (-1: none), or empty. A
    likely winner scored first sets a high best T, under which the bounds rule out more
    of the others; the winner is the same (ties still go to the lower index).
    XN (shadowed ART): each row's |x*| summed in any order (the fit's shadow pass has them),
    else empty (summed here over the span); |x*| only bounds T and enters the fast pass's
    T, whose margin holds for any order of the sum.
    With the text rule, a learning neuron's block sums follow it linearly (w + beta (x - w)
    summed per block; rounding far below _SAFE) and are summed afresh every _RESUM updates.
    """
    P, d = X.shape
    if order.shape[0] > 0:
        P = order.shape[0]
    cap = W.shape[0]
    nb = WB.shape[1]
    nbf = bptr.shape[0] - 1                      # fine blocks; nb - nbf coarse ones
    half = d // 2
    # the sample's block sums: row xr of XBs (the caller's XB, or one row summed here); rows
    # of X, XBs and W are indexed, never sliced (a slice is a reference counted atomically)
    XBs = XB if XB.shape[0] > 0 else np.zeros((1, nb))
    nz = np.empty(d, dtype=np.int64)
    margin = _tie_margin(d)
    for i in range(start, P):
        row = order[i] if order.shape[0] > 0 else i
        ur = np.uint64(row)
        xr = row if XB.shape[0] > 0 else 0
        xnorm = 0.0
        nnz = 0
        j0 = 0
        j1 = d
        if kind == _SHADOWED:                    # |x*| only bounds T: any order will do
            if XS.shape[0] > 0:
                j0 = XS[row, 0]
                j1 = XS[row, 1]
            else:
                j0, j1 = _row_span(X, row)
            j0, j1 = _widened(j0, j1, d)
            xnorm = XN[row] if XN.shape[0] > 0 else _row_bound_sum(X, row, j0, j1)
        elif kind == _ART1:                      # |I| = d / 2 for complement-coded input
            for j in range(d):
                xnorm += X[ur, j]
        if kind != _SHADOWED:                    # branch-free: nz[:nnz] = cells with x != 0
            for j in range(d):
                nz[nnz] = j
                nnz += X[ur, j] != 0.0
        bounded = N >= _MIN_BOUNDED and kind != _ART1
        first = hints[row] if hints.shape[0] > 0 and kind == _SHADOWED else -1
        if first >= N:
            first = -1
        if bounded and XB.shape[0] == 0:
            _fill_sums(X[row], bcell, bptr, cgrp, XBs[0])
        # shadowed: first the fast pass (unsure: a decision fell within the rounding margin)
        fast = kind == _SHADOWED
        while True:
            # score every output neuron: best = the resonating one of highest T (ties to the
            # lower index), -1 if none; top_t = the highest T of any neuron scored; unsure
            # (fast pass): some decision lay within the rounding margin of the fast sums.
            # Written out here, not a function: an inlined function's array arguments are
            # new references, counted atomically at every presentation.
            best = -1
            best_t = -np.inf
            top_t = 0.0
            unsure = False
            for kk in range(N + 1 if first >= 0 else N):   # choice function of every neuron
                k = kk
                if first >= 0:
                    k = first if kk == 0 else kk - 1
                    if kk > 0 and k == first:
                        continue
                if kind == _SHADOWED:                # T <= min(|x|, |w|) / max(|x|, |w|)
                    lo = xnorm if xnorm < wsum[k] else wsum[k]
                    hi = wsum[k] if xnorm < wsum[k] else xnorm
                    if _ruled_out_ratio(lo, hi, rho, best_t, top_t, learn):
                        continue
                if bounded and (kind == _SHADOWED or alpha + wsum[k] > 0.0):
                    if WB[k, 0] != WB[k, 0]:         # stale (NaN): recompute its block sums
                        _fill_sums(W[k], bcell, bptr, cgrp, WB[k])
                    if kind == _SHADOWED:            # T <= sa / so, compared without dividing
                        if nb > nbf:                 # coarse blocks first
                            sa, so = _block_minmax(XBs, xr, WB, k, nbf, nb)
                            if _ruled_out_ratio(sa, so, rho, best_t, top_t, learn):
                                continue
                        sa, so = _block_minmax(XBs, xr, WB, k, 0, nbf)
                        if _ruled_out_ratio(sa, so, rho, best_t, top_t, learn):
                            continue
                    else:
                        if nb > nbf:                 # coarse blocks first
                            tb, mb = _block_bound(XBs, xr, WB, k, nbf, nb, alpha, wsum[k], half)
                            if _ruled_out(tb, mb, rho, best_t, top_t, learn):
                                continue
                        tb, mb = _block_bound(XBs, xr, WB, k, 0, nbf, alpha, wsum[k], half)
                        if _ruled_out(tb, mb, rho, best_t, top_t, learn):
                            continue
                s_and = 0.0
                if kind == _SHADOWED:
                    if fast:
                        t = _shadowed_t_fast(X, row, W, k, j0, j1, xnorm, wsum[k])
                        if abs(t - rho) <= margin * (t if t > rho else rho):
                            unsure = True                          # T >= rho not decided
                        if t <= best_t and best_t - t <= margin * (best_t + t):
                            unsure = True                          # the best T not decided
                        elif t > best_t and best >= 0 and t - best_t <= margin * (best_t + t):
                            unsure = True
                    else:
                        t = _shadowed_t(X, row, W, k)          # eq. 6
                    m = t                                     # step 11: T is also the match
                else:
                    for q in range(nnz):             # x = 0 cells add min(0, w) = 0
                        j = nz[q]
                        xv = X[ur, j]
                        wv = W[k, j]
                        s_and += xv if xv < wv else wv
                    if kind == _FUZZY:
                        t = s_and / (alpha + wsum[k])
                        m = s_and / half
                    else:
                        t = alpha * s_and / (alpha - 1.0 + wsum[k])
                        m = s_and / xnorm if xnorm > 0.0 else 1.0
                if t != t:                           # NaN choice: never a candidate (artlib)
                    continue
                if t > top_t:
                    top_t = t
                if m >= rho and (t > best_t or (t == best_t and k < best)):
                    best = k                 # best T among resonating neurons, ties -> lower k
                    best_t = t
            if fast and (unsure or (exact_choice and best < 0 and not learn)):
                fast = False
                continue
            break
        if fast and exact_choice and best >= 0:  # the winner's T with the sequential sums
            best_t = _shadowed_t(X, row, W, best)
        if best >= 0:
            labels[i] = best
            choices[i] = best_t
            news[i] = False
            if learn:
                ub = np.uint64(best)
                wb_kept = False
                if kind == _FUZZY:
                    for j in range(d):
                        a = X[ur, j]
                        w = W[ub, j]
                        W[ub, j] = beta * (a if a < w else w) + (1.0 - beta) * w
                elif kind == _ART1:
                    for j in range(d):
                        a = X[ur, j]
                        w = W[ub, j]
                        W[ub, j] = a if a < w else w
                elif printed:
                    for j in range(d):
                        a = X[ur, j]
                        w = W[ub, j]
                        if a < w:
                            w = (1.0 - beta) * (w - a)           # eq. 11
                        elif a > w and w > 0.0:
                            w = (1.0 + beta) * (a - w)           # eq. 12
                        elif a > w:
                            w = beta * a                         # eq. 13
                        # a == w: unchanged                         eq. 14
                        W[ub, j] = w
                else:
                    _text_update(X, ur, W, ub, beta)             # text reading of eqs. 11-14
                    if bounded and (counts[best] + 1) % _RESUM != 0 and WB[best, 0] == WB[best, 0]:
                        for b in range(nb):
                            WB[best, b] = WB[best, b] + beta * (XBs[xr, b] - WB[best, b])
                        wb_kept = True
                if kind == _SHADOWED:            # |W| only bounds T (weights are >= 0)
                    wsum[best] = _row_bound_sum(W, best, 0, d)
                else:
                    s = 0.0
                    for j in range(d):
                        s += abs(W[ub, j])
                    wsum[best] = s
                if not wb_kept:
                    WB[best, 0] = np.nan         # block sums stale until a bound needs them
                counts[best] += 1
        elif not learn:
            labels[i] = -1
            choices[i] = top_t
            news[i] = False
        else:
            if N == cap:
                return i, N
            if kind == _SHADOWED:                # step 12 + eq. 10: new neuron, W = input
                _copy_row(X, ur, W, np.uint64(N))
                s = xnorm
            else:
                s = 0.0
                for j in range(d):
                    W[N, j] = X[ur, j]
                    s += abs(X[ur, j])
            if bounded:
                for b in range(nb):
                    WB[N, b] = XBs[xr, b]
            else:
                WB[N, 0] = np.nan
            wsum[N] = s
            counts[N] = 1
            labels[i] = N
            if kind == _FUZZY:
                choices[i] = s / (alpha + s)
            elif kind == _ART1:
                choices[i] = alpha * s / (alpha - 1.0 + s)
            else:
                choices[i] = 1.0
            news[i] = True
            N += 1
    return P, N


@njit(cache=True, nogil=True, inline='always')
def _row_span(X, row):
    """
    Return (start, stop): X[row]'s cells from its first to its last non-zero ((0, 0) if none).

    Indexed: a row's slice would be a counted reference.
    """
    d = X.shape[1]
    lo = 0
    while lo < d and X[row, lo] == 0.0:
        lo += 1
    if lo == d:
        return 0, 0
    hi = d
    while X[row, hi - 1] == 0.0:
        hi -= 1
    return lo, hi


_WIDE = 16   # _shadowed_t_fast's SIMD loop takes this many cells per turn


@njit(cache=True, nogil=True, inline='always')
def _widened(j0, j1, d):
    """
    Return the span [j0, j1) widened to a whole number of _WIDE cells within [0, d), if any.

    The cells added lie outside x's span, where x = 0 adds exactly 0 to |x ^ w| and |x|;
    so _shadowed_t_fast's loop runs without its scalar remainder (the sum's order is free).
    """
    n = -(-(j1 - j0) // _WIDE) * _WIDE
    if n > d:
        return 0, d
    if j0 + n <= d:
        return j0, j0 + n
    return d - n, d


@njit(cache=True, nogil=True)
def _text_update(X, ur, W, ub, beta):
    """W[ub] <- W[ub] + beta (X[ur] - W[ub]), cell by cell (the text rule; SIMD)."""
    j = np.uint64(0)
    d = np.uint64(X.shape[1])
    while j < d:
        w = W[ub, j]
        W[ub, j] = w + beta * (X[ur, j] - w)
        j += np.uint64(1)


@njit(cache=True, nogil=True)
def _copy_row(X, ur, W, un):
    """W[un] = X[ur] (eq. 10's new neuron), indexed and unsigned: SIMD, no counted slice."""
    j = np.uint64(0)
    d = np.uint64(X.shape[1])
    while j < d:
        W[un, j] = X[ur, j]
        j += np.uint64(1)


@njit(cache=True, nogil=True, inline='always')
def _shadowed_t(X, row, W, k):
    """T = |x ^ w| / |x v w| (eq. 6) for x = X[row], w = W[k], sums sequential over the cells."""
    s_and = 0.0
    s_or = 0.0
    for j in range(X.shape[1]):
        a = X[row, j]
        b = W[k, j]
        if a < b:
            s_and += a
            s_or += b
        else:
            s_and += b
            s_or += a
    return s_and / s_or if s_or > 0.0 else 1.0


@njit(cache=True, nogil=True, fastmath={'reassoc'})
def _shadowed_t_fast(X, row, W, k, j0, j1, xn, wn):
    """
    Return T of eq. 6 for x = X[row], w = W[k] from a reassociated (SIMD) sum of the minima.

    The minima are summed over x's cells [j0, j1) (x = 0 outside adds min(0, w) = 0),
    indexed rather than sliced (numba updates a slice's reference count atomically).

    |x v w| = |x| + |w| - |x ^ w| (max + min = a + b cell by cell); xn and wn are |x| and
    |w| summed in any order. Within _tie_margin(d) * T of _shadowed_t's value: with
    u = 2^-53, any order of summing d terms >= 0 errs by at most (d - 1) u of the sum, so
    this T lies within (4 d + 2) u T of the exact T (the three sums' errors are each at most
    (d - 1) u |x v w|, since |x| + |w| <= 2 |x v w|) and the sequential one within (2 d + 1) u T.
    """
    s_and = 0.0
    ur = np.uint64(row)
    j = np.uint64(j0)                        # unsigned: no wraparound, so SIMD loads
    while j < np.uint64(j1):
        a = X[ur, j]
        b = W[np.uint64(k), j]
        s_and += a if a < b else b
        j += np.uint64(1)
    s_or = (xn + wn) - s_and
    return s_and / s_or if s_or > 0.0 else 1.0


@njit(cache=True, nogil=True, inline='always')
def _tie_margin(d):
    """Relative bound on |fast T - sequential T| for d cells (twice the rigorous bound)."""
    return 2.0 * (4.0 * d + 8.0) * 2.0 ** -53


@njit(cache=True, nogil=True, fastmath={'reassoc'})
def _block_minmax(XB, xr, WB, k, b0, b1):
    """
    Return (sa, so): the sums of the minima and maxima of XB[xr] and WB[k], blocks b0..b1-1.

    sa >= |x^w| and so <= |x v w|, so sa / so bounds the shadowed T (reassociated sums:
    _ruled_out_ratio inflates the bound by _SAFE). Not inlined by numba (LLVM inlines it):
    numba's inlining would bind xb and WB as new references, counted atomically at every
    neuron, and drop the reassociation that makes the sums SIMD.
    """
    sa = 0.0
    so = 0.0
    for b in range(b0, b1):
        u = XB[xr, b]
        v = WB[k, b]
        sa += u if u < v else v
        so += v if u < v else u
    return sa, so


@njit(cache=True, nogil=True, fastmath={'reassoc'})
def _block_bound(XB, xr, WB, k, b0, b1, alpha, wsum_k, half):
    """
    Return fuzzy ART's (bound of T, bound of the match) from the block sums b0..b1-1.

    sa = sum of the minima of the block sums of x and w = WB[k] >= |x^w|; the sum is
    reassociated (SIMD): a bound is inflated by _SAFE before it rules a neuron out.
    """
    sa, _ = _block_minmax(XB, xr, WB, k, b0, b1)
    return sa / (alpha + wsum_k), sa / half


@njit(cache=True, nogil=True, inline='always')
def _ruled_out_ratio(num, den, rho, best_t, top_t, learn):
    """
    Tell _ruled_out(num / den, num / den, ...) without the division (den >= 0).

    den = 0 (then num = 0, a bound of 1) rules nothing out; every comparison is the
    division's times den.
    """
    a = num * _SAFE
    if a < best_t * den:
        return True
    if learn:
        return a < rho * den
    return a < rho * den and a < top_t * den


@njit(cache=True, nogil=True, inline='always')
def _ruled_out(tb, mb, rho, best_t, top_t, learn):
    """
    Tell whether the block bounds rule the neuron out.

    Bounds tb >= T and mb >= match show the neuron can neither resonate nor beat the best
    resonating T so far (classify: nor raise the best T reported when nothing resonates).
    """
    if tb * _SAFE < best_t:
        return True
    if learn:
        return mb * _SAFE < rho
    return mb * _SAFE < rho and tb * _SAFE < top_t


@njit(cache=True, nogil=True, inline='always')
def _fill_sums(x, bcell, bptr, cgrp, out):
    """out[:nbf] = x's fine block sums, out[nbf:] its coarse block sums (sums of fine ones)."""
    _fill_sums_in(x, bcell, bptr, cgrp, out, 0, x.shape[0])


@njit(cache=True, nogil=True, inline='always')
def _fill_sums_in(x, bcell, bptr, cgrp, out, j0, j1):
    """
    _fill_sums for an x that is 0 outside its cells [j0, j1).

    A block whose cells (sorted, as _check_dim lays them out) all lie outside sums to 0
    without being read. A block's sum: four interleaved partial sums over its cells
    bcell[bptr[b]:bptr[b + 1]] (bounds only: the order of the additions is free), written
    here rather than in a function per block (numba would count its array arguments).
    """
    nbf = bptr.shape[0] - 1
    for b in range(nbf):
        t = bptr[b]
        end = bptr[b + 1]
        if t == end or bcell[t] >= j1 or bcell[end - 1] < j0:
            out[b] = 0.0
            continue
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        a3 = 0.0
        while t + 4 <= end:
            a0 += x[bcell[t]]
            a1 += x[bcell[t + 1]]
            a2 += x[bcell[t + 2]]
            a3 += x[bcell[t + 3]]
            t += 4
        while t < end:
            a0 += x[bcell[t]]
            t += 1
        out[b] = (a0 + a1) + (a2 + a3)
    for c in range(nbf, out.shape[0]):
        out[c] = 0.0
    for b in range(cgrp.shape[0]):
        out[nbf + cgrp[b]] += out[b]


@njit(cache=True, nogil=True)
def _block_sums(W, bcell, bptr, cgrp, WB):
    """WB[k] = the fine and coarse block sums of W[k] (_fill_sums)."""
    for k in range(W.shape[0]):
        _fill_sums(W[k], bcell, bptr, cgrp, WB[k])


def _tiles(n: int, m: int, th: int, tw: int) -> np.ndarray:
    """Block index of each cell of a row-major (n, m) map cut into th x tw tiles."""
    r = np.arange(n)[:, None] // th
    c = np.arange(m)[None, :] // tw
    return (r * (-(-m // tw)) + c).reshape(-1).astype(np.int64)


def _check_unit(name: str, value, low_open: bool, high_open: bool) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f'{name} must be a number, got {value!r}')
    v = float(value)
    lo_ok = v > 0.0 if low_open else v >= 0.0
    hi_ok = v < 1.0 if high_open else v <= 1.0
    if not (lo_ok and hi_ok and math.isfinite(v)):
        lo, hi = '(' if low_open else '[', ')' if high_open else ']'
        raise ValueError(f'{name} must be in {lo}0, 1{hi}, got {value!r}')
    return v


class _ARTBase:
    """Shared machinery: weights, counts, learn/classify/fit, save/load."""

    _KIND = -1
    _INITIAL_CAPACITY = 16
    #: values that states saved before a parameter existed were made with
    _PARAMS_BEFORE_THEY_EXISTED: dict = {}

    def __init__(self) -> None:
        self._dim: int | None = None
        self._W = np.zeros((0, 0), dtype=np.float64)
        self._wsum = np.zeros(0, dtype=np.float64)
        self._counts = np.zeros(0, dtype=np.int64)
        self._blk = np.zeros(0, dtype=np.int64)           # block of each cell (pruning bounds)
        self._bcell = np.zeros(0, dtype=np.int64)         # cells sorted by block
        self._bptr = np.zeros(1, dtype=np.int64)          # block b: _bcell[_bptr[b]:_bptr[b + 1]]
        self._cgrp = np.zeros(0, dtype=np.int64)          # coarse block of each fine block
        self._WB = np.zeros((0, 0), dtype=np.float64)     # block sums of each neuron's weights
        self._nb = 0                                      # fine + coarse blocks per neuron
        self._N = 0
        self.n_samples = 0

    # -- subclass hooks -------------------------------------------------------------------
    def _params(self) -> dict:
        raise NotImplementedError

    def _kernel_args(self) -> tuple[float, float, float, bool]:
        """(alpha, rho, beta, printed) for the kernel."""
        raise NotImplementedError

    def _prepare(self, X: np.ndarray) -> np.ndarray:
        """Turn a batch of raw samples into (P, d) float64 C-contiguous kernel input."""
        raise NotImplementedError

    def _weight_max(self) -> float:
        return 1.0

    _BLOCK = 16

    def _blocks(self, d: int) -> np.ndarray:
        """Block index of each of the d inputs (the kernel's bounds): runs of _BLOCK cells."""
        return (np.arange(d) // self._BLOCK).astype(np.int64)

    _MIN_COARSE = 32   # fine blocks from which a coarse level of bounds pays

    def _coarse(self, nbf: int) -> np.ndarray:
        """Coarse block of each of the nbf fine blocks (empty: no coarse level): runs of 8."""
        if nbf < self._MIN_COARSE:
            return np.zeros(0, dtype=np.int64)
        return (np.arange(nbf) // 8).astype(np.int64)

    @property
    def params(self) -> dict:
        """Return the constructor keywords this network was made with (a copy)."""
        return dict(self._params())

    # -- storage ----------------------------------------------------------------------------
    @property
    def n_classes(self) -> int:
        """N, the number of output neurons (classes)."""
        return self._N

    @property
    def weights(self) -> np.ndarray:
        """Return a copy of the (N, d) weights W_k."""
        return self._W[:self._N].copy()

    @property
    def counts(self) -> np.ndarray:
        """How many samples each neuron has learned (a copy)."""
        return self._counts[:self._N].copy()

    def reset(self, capacity: int | None = None) -> None:
        """Forget everything (N = 0); the input size is kept (room for `capacity` neurons)."""
        self._N = 0
        self.n_samples = 0
        if self._dim is not None:
            self._alloc(self._dim, capacity or self._INITIAL_CAPACITY)

    def _alloc(self, d: int, cap: int) -> None:
        """
        Make room for cap neurons, keeping the first N.

        Rows from N on are never read before the kernel writes them (a new neuron's W, sums,
        count and block sums), so they are left unset: zeroing them (calloc on reused heap
        memory) cost as much as a small fit's presentations.
        """
        W = np.empty((cap, d), dtype=np.float64)
        wsum = np.empty(cap, dtype=np.float64)
        counts = np.empty(cap, dtype=np.int64)
        WB = np.empty((cap, self._nb), dtype=np.float64)
        n = self._N
        if n:
            W[:n] = self._W[:n]
            wsum[:n] = self._wsum[:n]
            counts[:n] = self._counts[:n]
            WB[:n] = self._WB[:n]
        self._W, self._wsum, self._counts, self._WB = W, wsum, counts, WB

    def _check_dim(self, d: int, alloc: bool = True) -> None:
        """Fix the input size (and block layout) at the first input; alloc: room for neurons."""
        if self._dim is None:
            self._dim = int(d)
            key = (type(self), self._dim, getattr(self, 'input_shape', None),
                   getattr(self, 'registration', None))
            layout = _LAYOUTS.get(key)
            if layout is None:                   # shared by networks of the same layout
                blk = self._blocks(self._dim)
                bcell = np.argsort(blk, kind='stable').astype(np.int64)
                bptr = np.searchsorted(blk[bcell], np.arange(int(blk.max()) + 2)).astype(np.int64)
                cgrp = self._coarse(int(blk.max()) + 1)
                nb = int(blk.max()) + 1 + (int(cgrp.max()) + 1 if cgrp.size else 0)
                layout = (blk, bcell, bptr, cgrp, nb)
                _LAYOUTS[key] = layout
            self._blk, self._bcell, self._bptr, self._cgrp, self._nb = layout
            if alloc:
                self._alloc(self._dim, self._INITIAL_CAPACITY)
        elif d != self._dim:
            raise ValueError(f'input has {d} values, the network was built for {self._dim}')

    def _present(self, Xp: np.ndarray, learn: bool, exact_choice: bool = False, XB=None,
                 order=None, spans=None, hints=None):
        """
        Run the kernel over prepared samples; grows the weight array by doubling.

        exact_choice: the returned choices are the sequential sums' T (one-sample calls
        report it); otherwise only the labels and weights are (they always are).
        XB: the block sums of Xp's rows (as _block_sums gives them), if the caller has them.
        order: present only these rows of Xp, in this order (labels follow the order).
        spans: each row's span of non-zero cells (_structure_and_shadow), if the caller has them.
        hints: per row of Xp, a neuron to score first (-1: none); the labels do not depend on it.
        """
        if order is None:
            order = _NO_ORDER
        P = Xp.shape[0] if order.shape[0] == 0 else order.shape[0]
        self._check_dim(Xp.shape[1])
        labels = np.empty(P, dtype=np.int64)
        choices = np.empty(P, dtype=np.float64)
        news = np.zeros(P, dtype=np.bool_)
        alpha, rho, beta, printed = self._kernel_args()
        if XB is None:
            XB = _NO_BLOCKS                      # _run then sums each sample's blocks itself
        if spans is None:
            spans = _NO_SPANS
        if hints is None:
            hints = _NO_HINTS
        i = 0
        while True:
            i, self._N = _run(self._KIND, Xp, i, self._W, self._wsum, self._WB, self._bcell,
                              self._bptr, self._cgrp, self._counts, self._N,
                              alpha, rho, beta, printed, learn, labels, choices, news,
                              exact_choice, XB, order, spans, hints, _NO_NORMS)
            if i >= P:
                break
            self._alloc(self._dim, 2 * self._W.shape[0])
        if learn:
            self.n_samples += P
        return labels, choices, news

    # -- the interface ------------------------------------------------------------------------
    def _one(self, x, learn: bool) -> Recognition:
        Xp = self._prepare(np.asarray(x)[None])
        labels, choices, news = self._present(Xp, learn, True)
        return Recognition(class_id=int(labels[0]), choice=float(choices[0]),
                           new_class=bool(news[0]), n_classes=self._N, learned=learn)

    def learn(self, x) -> Recognition:
        """Working mode: choose (or create) the class of one sample and update its weights."""
        return self._one(x, True)

    def classify(self, x) -> Recognition:
        """Inspect only: the class one sample would trigger, no update; -1 if none resonates."""
        return self._one(x, False)

    def learn_many(self, X) -> np.ndarray:
        """learn() for each sample of a batch in order; returns the labels."""
        return self._present(self._prepare(np.asarray(X)), True)[0]

    def classify_many(self, X) -> np.ndarray:
        """classify() for each sample of a batch (no learning); -1 where no class resonates."""
        X = np.asarray(X)
        if self._dim is None:
            return np.full(X.shape[0], -1, dtype=np.int64)
        return self._present(self._prepare(X), False)[0]

    def fit(self, X) -> np.ndarray:
        """Start from an empty network and learn every sample once, in order; returns labels."""
        self.reset()
        self.labels_ = self.learn_many(X)
        return self.labels_

    # -- save / load ------------------------------------------------------------------------
    def _extra_state(self) -> dict:
        return {}

    def to_state(self) -> dict:
        """Plain dict (versioned, no pickle): parameters, weights (N, d), counts (N,)."""
        state = {
            'format': STATE_FORMAT,
            'version': STATE_VERSION,
            'network': type(self).__name__,
            'params': self._params(),
            'dim': -1 if self._dim is None else int(self._dim),
            'n_classes': int(self._N),
            'n_samples': int(self.n_samples),
            'weights': self._W[:self._N].copy(),
            'counts': self._counts[:self._N].copy(),
        }
        state.update(self._extra_state())
        return state

    def _load_extra(self, state: dict) -> None:
        pass

    @classmethod
    def from_state(cls, state: dict):
        """Rebuild a network from to_state(); raises ValueError naming what is wrong."""
        if not isinstance(state, dict):
            raise ValueError(f'state must be a dict, got {type(state).__name__}')
        for key in (
            'format',
            'version',
            'network',
            'params',
            'dim',
            'n_classes',
            'weights',
            'counts',
        ):
            if key not in state:
                raise ValueError(f'state is missing key {key!r}')
        if state['format'] != STATE_FORMAT:
            raise ValueError(f"state format is {state['format']!r}, expected {STATE_FORMAT!r}")
        if state['version'] != STATE_VERSION:
            raise ValueError(
                f"state version {state['version']!r} is not supported (expected {STATE_VERSION})")
        if state['network'] != cls.__name__:
            raise ValueError(f"state holds a {state['network']!r}, not a {cls.__name__}")
        if not isinstance(state['params'], dict):
            raise ValueError('state params must be a dict')
        try:
            net = cls(**{**cls._PARAMS_BEFORE_THEY_EXISTED, **state['params']})
        except TypeError as exc:
            raise ValueError(f'state params are invalid: {exc}') from None
        n = _state_int(state, 'n_classes', 0)
        dim = _state_int(state, 'dim', -1)
        net.n_samples = _state_int(state, 'n_samples', 0) if 'n_samples' in state else 0
        W = np.asarray(state['weights'])
        counts = np.asarray(state['counts'])
        if W.dtype.kind not in 'fiu':
            raise ValueError(f'state weights must be numeric, got dtype {W.dtype}')
        if counts.dtype.kind not in 'iu':
            raise ValueError(f'state counts must be integers, got dtype {counts.dtype}')
        if n > 0 and dim < 1:
            raise ValueError('state has classes but no input size (dim)')
        if W.shape != (n, max(dim, 0)) and not (n == 0 and W.size == 0):
            raise ValueError(f'state weights have shape {W.shape}, expected {(n, dim)}')
        if counts.shape != (n,):
            raise ValueError(f'state counts have shape {counts.shape}, expected {(n,)}')
        if n and not np.all(np.isfinite(W)):
            raise ValueError('state weights contain NaN or infinity')
        wmax = net._weight_max()
        if n and (W.min() < 0.0 or W.max() > wmax):
            raise ValueError(f'state weights must lie in [0, {wmax}]')
        if n and counts.min() < 1:
            raise ValueError('state counts must be >= 1')
        net._load_extra(state)
        if dim >= 1:
            net._check_dim(dim)
            net._alloc(dim, max(net._INITIAL_CAPACITY, 1 << max(n - 1, 0).bit_length()))
            net._W[:n] = W
            net._counts[:n] = counts
            net._N = n
            net._restore_sums(n)
        return net

    def _restore_sums(self, n: int) -> None:
        """|W| and the block sums of the first n neurons, loaded (from_state)."""
        for k in range(n):                           # sequential sums, as the kernel keeps them
            self._wsum[k] = _seq_sum(self._W[k])
        _block_sums(self._W[:n], self._bcell, self._bptr, self._cgrp, self._WB[:n])


@njit(cache=True, nogil=True)
def _row_sums(X):
    """Return each row's sum, left to right."""
    out = np.zeros(X.shape[0], dtype=np.float64)
    for i in range(X.shape[0]):
        s = 0.0
        for j in range(X.shape[1]):
            s += X[i, j]
        out[i] = s
    return out


@njit(cache=True)
def _seq_sum(w):
    s = 0.0
    for j in range(w.shape[0]):
        s += abs(w[j])
    return s


@njit(cache=True, nogil=True, fastmath={'reassoc'})
def _check_complement_coded(X):
    """
    Check that samples are complement coded; return an error code.

    0 if every value lies in [0, 1] and every row sums to d/2 (+-0.01); 1 if a value is
    outside [0, 1] (or NaN); 2 if a row's sum is off.
    """
    P, d = X.shape
    bad = 0
    for i in range(P):
        s = 0.0
        ok = True
        for j in range(d):
            v = X[i, j]
            ok &= v >= 0.0 and v <= 1.0
            s += v
        if not ok:
            return 1
        if not abs(s - d / 2) <= 0.01:
            bad = 2
    return bad


def _state_int(state: dict, key: str, minimum: int) -> int:
    v = state[key]
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < minimum:
        raise ValueError(f'state {key} must be an integer >= {minimum}, got {v!r}')
    return int(v)


def _binary(X: np.ndarray, ndim: int, what: str, check_uint8: bool = True) -> np.ndarray:
    """
    Validate a batch of 0/1 samples with `ndim` dims per sample; returns bool.

    check_uint8=False: uint8 values above 1 are left to the caller (a compiled pass that
    reads every cell anyway checks them; the bool view keeps the bytes).
    """
    X = np.asarray(X)
    if X.ndim != ndim + 1:
        raise ValueError(
            f'{what} must have {ndim} dimension(s) per sample, got shape {X.shape[1:]}')
    if X.dtype == np.bool_:
        return X
    if X.dtype == np.uint8:                      # the usual maps: one reduction, no copy
        if check_uint8 and X.size and X.max() > 1:
            raise ValueError(f'{what} must hold only 0 and 1')
        return X.view(np.bool_)
    if X.dtype.kind not in 'fiu' or not np.all((X == 0) | (X == 1)):
        raise ValueError(f'{what} must hold only 0 and 1')
    return X.astype(bool)


@njit(cache=True, nogil=True)
def _structure_and_shadow(X, minority, centroid, depth, chess, table, S, Xs, dn):
    """_structure_and_blocks without spans, masses and block sums (one-sample calls)."""
    return _structure_and_blocks(X, minority, centroid, depth, chess, table, S, Xs, dn,
                                 np.empty((0, 2), dtype=np.int64), np.empty(0, dtype=np.float64),
                                 np.empty((0, 1), dtype=np.float64), np.empty(0, dtype=np.int64),
                                 np.empty(1, dtype=np.int64), np.empty(0, dtype=np.int64),
                                 np.empty((0, 1), dtype=np.uint64), 0)


@njit(cache=True, nogil=True)
def _structure_and_blocks(X, minority, centroid, depth, chess, table, S, Xs, dn, spans, mass,
                          XB, bcell, bptr, cgrp, keys, tile):
    """
    Compute every map's structure and its X* (step 4) in one pass.

    ShadowedART.structure and its X* (step 4) of every (n, m) map of X in one pass:
    S[p] = the structure (minority polarity, centroid registration), Xs[p] = table[level]
    flattened. Integer arithmetic throughout, so the result is exactly that of
    structure() + shadow_transform(); returns whether a value of X exceeds 1 (then the
    outputs are not those of a binary map). Unless empty: spans[p] = X*'s cells [start, stop)
    from its first to its last non-zero (_row_span), mass[p] = |X*| (_row_bound_sum), XB[p]
    its block sums (_fill_sums), taken while the row is in cache; keys[p, r] = row r of
    the structure as bits (cell c: bit c; frames of at most 64 columns), for
    ccs.rank_of_bit_rows. S of one map only (shape (1, fn, fm)) serves every map in turn
    (a compiled fit that needs the bit rows alone: less memory to write and keep in cache).
    tile > 0: the blocks are _tiles(fn, fm, tile, tile) (with cgrp's coarse level), summed
    by _tile_sums (contiguous, SIMD) instead of cell by cell from bcell.
    """
    P, n, m = X.shape
    fn, fm = S.shape[1], S.shape[2]
    level = np.empty((fn, fm), dtype=np.int64)
    rows = np.empty((depth + 1, fn + 2), dtype=np.uint64)
    big = False
    nm = np.uint64(n * m)
    X2 = X.reshape(P, n * m)                          # flat loops over a whole map: SIMD
    S2 = S.reshape(S.shape[0], fn * fm)
    # a scratch S (one map, several maps) with the map as the frame: the bit rows straight
    # from the bytes read as words (_map_bits), S never written
    words = S.shape[0] < P and not centroid and fm <= 64 and (n * m) % 8 == 0
    XW = X2.view(np.uint64) if words else np.empty((0, 1), dtype=np.uint64)
    flat = np.empty((n * m + 63) // 64 + 1, dtype=np.uint64)
    for p in range(P):
        up = np.uint64(p)
        sp = p if S.shape[0] == P else 0              # S's row for this map
        usp = np.uint64(sp)
        if words:
            count, top_big = _map_bits(XW, p, n, m, flat, rows)
            big |= top_big
        else:
            count, top = _count_and_or(X2, up, nm)
            big |= top > 1
        inv = minority and 2 * count > n * m          # density > 1/2: the free cells
        dn[p] = n * m - count if inv else count       # the structure's density (eq. 3)
        if words:
            if inv:
                full = ~np.uint64(0) >> np.uint64(64 - m)
                for r in range(n):
                    rows[0, r + 1] ^= full
        elif not centroid:                            # the frame is the map
            t = np.uint64(0)
            while t < nm:
                S2[usp, t] = (X2[up, t] != 0) != inv
                t += np.uint64(1)
        else:
            t = np.uint64(0)
            while t < np.uint64(fn * fm):
                S2[usp, t] = False
                t += np.uint64(1)
            k = 0
            rsum = 0
            csum = 0
            for r in range(n):
                for c in range(m):
                    if (X[p, r, c] != 0) != inv:
                        k += 1
                        rsum += r
                        csum += c
            if k > 0:
                r0 = (2 * rsum + k) // (2 * k)        # floor(mean + 1/2), as register_centroid
                c0 = (2 * csum + k) // (2 * k)
                for r in range(n):
                    for c in range(m):
                        if (X[p, r, c] != 0) != inv:
                            S[sp, r + (n - 1) - r0, c + (m - 1) - c0] = True
        if fm <= 64:                                  # rows and maps indexed, not sliced:
            if words:                                 # no reference counted at each map
                j0, j1 = _shadow_of_rows(fn, fm, depth, chess, table, rows, Xs, p)
            else:
                j0, j1 = _shadow_bits(S, sp, depth, chess, table, rows, Xs, p)
            if keys.shape[0] > 0:
                for r in range(fn):
                    keys[p, r] = rows[0, r + 1]
        else:
            ring_levels(S[sp], depth, chess, level)
            for r in range(fn):
                for c in range(fm):
                    Xs[p, r * fm + c] = table[level[r, c]]
            j0, j1 = _row_span(Xs, p) if spans.shape[0] > 0 else (0, 0)
        if spans.shape[0] > 0:
            spans[p, 0] = j0
            spans[p, 1] = j1
            mass[p] = _row_bound_sum(Xs, p, j0, j1)   # the zeros outside add exactly 0
        if XB.shape[0] > 0:
            if tile > 0:
                _tile_sums(Xs, p, fn, fm, tile, cgrp, XB)
            elif spans.shape[0] > 0:
                _fill_sums_in(Xs[p], bcell, bptr, cgrp, XB[p], j0, j1)
            else:
                _fill_sums(Xs[p], bcell, bptr, cgrp, XB[p])
    return big


@njit(cache=True, nogil=True)
def _count_and_or(X2, up, nm):
    """
    Return (non-zero cells, OR of the values) of map X2[up] (uint8 cells).

    The OR exceeds 1 exactly when a value does (a value above 1 sets a bit above bit 0).
    The count runs in 16-bit lanes over chunks of 255 * 256 cells at most (no overflow),
    the OR in bytes: SIMD lanes 4 and 8 times as wide as 64-bit sums.
    """
    count = 0
    top = np.uint8(0)
    t = np.uint64(0)                                  # unsigned: no wraparound, so SIMD
    chunk = np.uint64(65280)
    while t < nm:
        end = t + chunk if t + chunk < nm else nm
        c16 = np.uint16(0)
        while t < end:
            v = X2[up, t]
            c16 = np.uint16(c16 + np.uint16(v != 0))
            top = np.uint8(top | v)
            t += np.uint64(1)
        count += int(c16)
    return count, top


@njit(cache=True, nogil=True, fastmath={'reassoc'})
def _row_bound_sum(X, p, j0, j1):
    """
    Return sum(X[p, j0:j1]), reassociated (SIMD; rounding differs from a plain sum by ~1e-16).

    For the shadowed ART's masses |x*| and |W|, which only feed bounds (inflated by _SAFE).
    Indexed: a row's slice would be a counted reference.
    """
    s = 0.0
    up = np.uint64(p)
    j = np.uint64(j0)
    while j < np.uint64(j1):
        s += X[up, j]
        j += np.uint64(1)
    return s


@njit(cache=True, nogil=True, fastmath={'reassoc'})
def _tile_sums(Xs, p, fn, fm, tile, cgrp, XB):
    """
    XB[p] = the fine and coarse block sums (_fill_sums) of row p of Xs, for _tiles' blocks.

    Row p is an (fn, fm) map, row-major; fine block (R, t) holds its tile x tile tile at
    rows R tile.. and columns t tile.. (_tiles). A whole 4 x 4 tile is summed by loops of
    constant length (unrolled: four contiguous runs of 4 cells, SIMD), any other tile cell
    by cell; bounds only, so the order of the additions is free (as in _fill_sums_in).
    """
    nt = -(-fm // tile)
    nR = -(-fn // tile)
    nbf = nR * nt
    up = np.uint64(p)
    ufm = np.uint64(fm)
    for R in range(nR):
        r0 = R * tile
        for t in range(nt):
            c0 = t * tile
            base = np.uint64(r0) * ufm + np.uint64(c0)
            s = 0.0
            if tile == 4 and r0 + 4 <= fn and c0 + 4 <= fm:
                for i in range(4):
                    o = base + np.uint64(i) * ufm
                    for j in range(4):
                        s += Xs[up, o + np.uint64(j)]
            else:
                for r in range(r0, min(fn, r0 + tile)):
                    o = np.uint64(r) * ufm
                    for c in range(c0, min(fm, c0 + tile)):
                        s += Xs[up, o + np.uint64(c)]
            XB[up, np.uint64(R * nt + t)] = s
    for b in range(nbf, XB.shape[1]):
        XB[up, b] = 0.0
    for b in range(cgrp.shape[0]):
        XB[up, nbf + cgrp[b]] += XB[up, b]


@njit(cache=True, nogil=True)
def _fit_compiled(X, minority, centroid, depth, chess, table, fn, fm, nb, bcell, bptr, cgrp,
                  c_max, first_min, rho, beta, printed, tile):
    """
    Run ShadowedART.fit's steps 2-8 in one compiled call (frames of at most 64 columns).

    The structures and X* (step 4) with their densities (eq. 3), spans, masses, block sums
    and bit rows in one pass (_structure_and_blocks); the canonical ranks from the bit rows
    (ccs.rank_of_bit_rows); CCS (steps 3-6, ccs.seek_compiled); then the weights, with room
    for a class per presentation, and the presentations of step 7 (the centres) and step 8
    (every sample, its centre's class scored first) by _run. The same functions as the
    step-by-step path, so the same centres, labels and weights, without a Python call, an
    intermediate array handed back or a dispatch between the steps. Returns (big, centres,
    labels, W, wsum, WB, counts, N); big: a value of X exceeds 1 (nothing else is valid).
    """
    P = X.shape[0]
    d = fn * fm
    S = np.empty((1, fn, fm), dtype=np.bool_)    # one map's structure at a time: the bit rows
    Xs = np.empty((P, d), dtype=np.float64)      # (keys) are what the ranks need
    dn = np.empty(P, dtype=np.float64)
    spans = np.empty((P, 2), dtype=np.int64)
    mass = np.empty(P, dtype=np.float64)
    XB = np.empty((P, nb), dtype=np.float64)
    keys = np.empty((P, fn), dtype=np.uint64)
    big = _structure_and_blocks(X, minority, centroid, depth, chess, table, S, Xs, dn, spans,
                                mass, XB, bcell, bptr, cgrp, keys, tile)        # step 4
    if big:
        none = np.empty(0, dtype=np.int64)
        return (True, none, none, np.empty((0, d), dtype=np.float64), np.empty(0),
                np.empty((0, nb), dtype=np.float64), none, 0)
    rank, group = rank_of_bit_rows(keys, fm)
    centres = seek_compiled(Xs, dn, spans, mass, rank, group, c_max, first_min)   # steps 3-6
    C = centres.shape[0]
    cap = C + P                                  # a class per presentation at most
    W = np.empty((cap, d), dtype=np.float64)
    wsum = np.empty(cap, dtype=np.float64)
    counts = np.empty(cap, dtype=np.int64)
    WB = np.empty((cap, nb), dtype=np.float64)
    step7 = np.empty(C, dtype=np.int64)          # compiled _run (half the code to fetch)
    choices = np.empty(max(C, P), dtype=np.float64)
    news = np.zeros(max(C, P), dtype=np.bool_)
    none = np.empty(0, dtype=np.int64)
    N = np.int64(0)                              # not a literal 0: steps 7 and 8 share one
    _, N = _run(_SHADOWED, Xs, 0, W, wsum, WB, bcell, bptr, cgrp, counts, N, 0.0, rho, beta,
                printed, True, step7, choices, news, False, XB, centres, spans, none,
                mass)                                                                  # step 7
    hints = np.full(P, -1, dtype=np.int64)       # step 8 scores first a centre's own class
    for q in range(C):
        hints[centres[q]] = step7[q]
    labels = np.empty(P, dtype=np.int64)
    _, N = _run(_SHADOWED, Xs, 0, W, wsum, WB, bcell, bptr, cgrp, counts, N, 0.0, rho, beta,
                printed, True, labels, choices, news, False, XB, none, spans, hints,
                mass)                                                                  # step 8
    return False, centres, labels, W, wsum, WB, counts, N


@njit(cache=True, nogil=True)
def _shadow_bits(S, sp, depth, chess, table, rows, Xs, p):
    """
    Write X* of structure S[sp] (at most 64 columns) into row p of Xs (row-major), as bit rows.

    rows[0, r + 1] = row r of the structure as bits (cell c: bit c), then _shadow_of_rows.
    """
    fn, fm = S.shape[1], S.shape[2]
    usp = np.uint64(sp)
    for r in range(fn):
        bits = np.uint64(0)
        for c in range(fm):                         # branch-free: the cells are data
            bits |= np.uint64(S[usp, r, c]) << np.uint64(c)
        rows[0, r + 1] = bits
    return _shadow_of_rows(fn, fm, depth, chess, table, rows, Xs, p)


_LSB = np.uint64(0x0101010101010101)   # bit 0 of each of a word's 8 bytes
_PACK = np.uint64(0x0102040810204080)  # (w & _LSB) * _PACK >> 56: byte j's bit 0 as bit j


@njit(cache=True, nogil=True)
def _map_bits(XW, p, n, m, flat, rows):
    """
    Return (count, big): rows[0, r + 1] = row r of map p as bits, straight from its bytes.

    XW[p] is the (n, m) map of uint8 cells read as 8-byte words (n m a multiple of 8):
    each word's 8 bit-0s are packed into 8 bits of flat (the map's cells in row-major
    order, cell t as bit t % 64 of word t // 64), then each row's m bits are cut out.
    count = the cells whose bit 0 is set (the obstacles of a binary map); big = a byte
    exceeds 1 (then nothing is valid, as in _count_and_or). A dozen integer operations per
    8 cells instead of a shift and an OR per cell and a bool structure written and read.
    """
    nw = (n * m) // 8
    for i in range(flat.shape[0]):
        flat[i] = 0
    count = np.uint64(0)
    top = np.uint64(0)
    for i in range(nw):
        w = XW[p, i]
        top |= w
        b = w & _LSB
        count += (b * _LSB) >> np.uint64(56)    # the bytes' bit 0s summed in the top byte
        flat[i >> 3] |= ((b * _PACK) >> np.uint64(56)) << np.uint64((i & 7) * 8)
    full = ~np.uint64(0) >> np.uint64(64 - m)
    for r in range(n):
        o = r * m
        sh = np.uint64(o & 63)
        v = flat[o >> 6] >> sh
        if (o & 63) + m > 64:
            v |= flat[(o >> 6) + 1] << (np.uint64(64) - sh)
        rows[0, r + 1] = v & full
    return int(count), (top & ~_LSB) != 0


@njit(cache=True, nogil=True)
def _shadow_of_rows(fn, fm, depth, chess, table, rows, Xs, p):
    """
    Write X* of the structure in rows[0] (at most 64 columns) into row p of Xs, row-major.

    rows[0, r + 1] holds row r of the structure as bits (cell c: bit c); rows[k, r + 1]
    is set to the cells of row r within distance k of an obstacle: each level is the
    previous one dilated by one cell (3 x 3 square: chessboard, cross: taxicab), outside
    the map free. A cell's level is the first k whose row holds it, so
    out = table[level] exactly as ring_levels gives it (integer operations only).
    Returns out's span [start, stop) from its first to its last non-zero cell (_row_span), read
    off the deepest level's rows (table[depth + 1] = 0 outside them; (0, 0) if none).
    """
    one = np.uint64(1)
    full = ~np.uint64(0) >> np.uint64(64 - fm)
    for k in range(depth + 1):
        rows[k, 0] = 0
        rows[k, fn + 1] = 0
    for k in range(1, depth + 1):
        for r in range(1, fn + 1):
            up = rows[k - 1, r - 1]
            mid = rows[k - 1, r]
            down = rows[k - 1, r + 1]
            if chess:
                v = up | mid | down
                rows[k, r] = (v | (v << one) | (v >> one)) & full
            else:
                rows[k, r] = (up | mid | down | (mid << one) | (mid >> one)) & full
    last = depth + 1
    zero = table[last]
    j0 = 0                                          # the span: first and last non-zero rows,
    j1 = 0                                          # then their first and last cells
    r0 = 0
    while r0 < fn and rows[depth, r0 + 1] == 0:
        r0 += 1
    if r0 < fn:
        r1 = fn - 1
        while rows[depth, r1 + 1] == 0:
            r1 -= 1
        m = rows[depth, r0 + 1]
        c = 0
        while (m >> np.uint64(c)) & one == 0:
            c += 1
        j0 = r0 * fm + c
        m = rows[depth, r1 + 1]
        c = fm - 1
        while (m >> np.uint64(c)) & one == 0:
            c -= 1
        j1 = r1 * fm + c + 1
    ufm = np.uint64(fm)
    up = np.uint64(p)
    for r in range(fn):                             # X* = table[level]: the levels are nested
        o = np.uint64(r) * ufm                      # (R_0 in R_1 ... in R_depth), so the row
        c = np.uint64(0)                            # is first the value beyond the shadow, then
        while c < ufm:                              # each level from the deepest up written
            Xs[up, o + c] = zero                    # over it where its bit row holds the cell
            c += one                                # (masked stores: the loops vectorise)
        if rows[depth, r + 1] == 0:
            continue
        for k in range(depth, -1, -1):
            m = rows[k, r + 1]
            if m == 0:                              # nested: no inner level holds a cell
                break
            tk = table[k]
            c = np.uint64(0)
            while c < ufm:
                if (m >> c) & one:
                    Xs[up, o + c] = tk
                c += one
    return j0, j1


def register_centroid(S: np.ndarray) -> np.ndarray:
    """
    Move each map so its centroid lands on the centre of a larger frame.

    (P, n, m) boolean -> (P, 2n-1, 2m-1): each map moved so the rounded centroid of its
    true cells lands on the frame's centre (n-1, m-1); nothing falls off. The centroid is
    rounded half up in integer arithmetic, so a map translated by (a, b) cells (and not
    clipped) gives exactly the same output. Empty maps stay empty.
    """
    S = np.asarray(S, dtype=bool)
    P, n, m = S.shape
    out = np.zeros((P, 2 * n - 1, 2 * m - 1), dtype=bool)
    p, r, c = np.nonzero(S)
    if p.size == 0:
        return out
    count = np.bincount(p, minlength=P).astype(np.int64)
    rsum = np.bincount(p, weights=r, minlength=P).astype(np.int64)   # exact: integer sums
    csum = np.bincount(p, weights=c, minlength=P).astype(np.int64)
    safe = np.maximum(count, 1)
    r0 = (2 * rsum + safe) // (2 * safe)      # floor(mean + 1/2)
    c0 = (2 * csum + safe) // (2 * safe)
    out[p, r + (n - 1) - r0[p], c + (m - 1) - c0[p]] = True
    return out


def complement_code(X: np.ndarray, lower=0.0, upper=1.0) -> np.ndarray:
    """
    Min-max scale each column from [lower, upper] to [0, 1] and complement code: I = (a, 1 - a).

    With lower=0, upper=1 this equals artlib's prepare_data after set_data_bounds(zeros, ones).
    """
    X = np.asarray(X, dtype=np.float64)
    X = X.reshape(X.shape[0], -1) if X.ndim > 2 else np.atleast_2d(X)
    lo = np.broadcast_to(np.asarray(lower, dtype=np.float64), X.shape[1:])
    hi = np.broadcast_to(np.asarray(upper, dtype=np.float64), X.shape[1:])
    rng = hi - lo
    a = np.zeros_like(X)
    ok = rng != 0
    a[:, ok] = (X[:, ok] - lo[ok]) / rng[ok]
    return np.hstack([a, 1.0 - a])


class FuzzyART(_ARTBase):
    """
    Standard fuzzy ART (Carpenter, Grossberg & Rosen 1991) on complement-coded input.

    T_j = |I ^ w_j| / (alpha + |w_j|); resonance if |I ^ w_j| / |I| >= rho, tried in
    descending T (ties to the lower index); w_j <- beta (I ^ w_j) + (1 - beta) w_j;
    a new category starts at w = I whatever beta is (as artlib). Input rows must be
    complement coded in [0, 1] (see ``complement_code``).
    """

    _KIND = _FUZZY

    def __init__(self, rho: float = 0.75, alpha: float = 1e-3, beta: float = 1.0):
        super().__init__()
        self.rho = _check_unit('rho', rho, False, False)
        if (
            isinstance(alpha, bool)
            or not isinstance(alpha, (int, float, np.integer, np.floating))
            or not (float(alpha) >= 0.0 and math.isfinite(float(alpha)))
        ):
            raise ValueError(f'alpha must be a number >= 0, got {alpha!r}')
        self.alpha = float(alpha)
        self.beta = _check_unit('beta', beta, True, False)

    def _params(self) -> dict:
        return {'rho': self.rho, 'alpha': self.alpha, 'beta': self.beta}

    def _kernel_args(self):
        return self.alpha, self.rho, self.beta, False

    @staticmethod
    def prepare_data(X) -> np.ndarray:
        """Grids or vectors in [0, 1] -> complement-coded rows (artlib with bounds 0 and 1)."""
        return complement_code(X)

    def _prepare(self, X: np.ndarray) -> np.ndarray:
        if X.ndim != 2:
            raise ValueError(f'FuzzyART takes prepared (P, d) rows, got shape {X.shape}')
        X = np.ascontiguousarray(X, dtype=np.float64)
        d = X.shape[1]
        if d == 0 or d % 2:
            raise ValueError(f'complement-coded input needs an even, non-zero length, got {d}')
        bad = _check_complement_coded(X)
        if bad == 1:
            raise ValueError('fuzzy ART input must lie in [0, 1] (use complement_code)')
        if bad == 2:
            raise ValueError('fuzzy ART input is not complement coded (use complement_code)')
        return X


class ART1(_ARTBase):
    """
    ART1 with fast learning (Carpenter & Grossberg 1987) on binary vectors or grids.

    T_j = L |I ^ w_j| / (L - 1 + |w_j|); resonance if |I ^ w_j| / |I| >= rho (best T
    first, ties to the lower index); w_j <- I ^ w_j; a new category starts at w = I.
    """

    _KIND = _ART1

    def __init__(self, rho: float = 0.7, L: float = 2.0):
        super().__init__()
        self.rho = _check_unit('rho', rho, False, False)
        if isinstance(L, bool) or not isinstance(L, (int, float, np.integer, np.floating)) \
                or not (float(L) > 1.0 and math.isfinite(float(L))):
            raise ValueError(f'L must be a number > 1, got {L!r}')
        self.L = float(L)

    def _params(self) -> dict:
        return {'rho': self.rho, 'L': self.L}

    def _kernel_args(self):
        return self.L, self.rho, 1.0, False

    def _prepare(self, X: np.ndarray) -> np.ndarray:
        X = np.asarray(X)
        if X.ndim < 2:
            raise ValueError(f'ART1 takes a batch of binary samples, got shape {X.shape}')
        flat = X.reshape(X.shape[0], -1)
        return np.ascontiguousarray(_binary(flat, 1, 'ART1 input'), dtype=np.float64)


class ShadowedART(_ARTBase):
    """
    The modified fuzzy ART with shadowed hidden layer (paper, sec. 3.2.2).

    Input: (n, m) binary work-space matrices X (1 = obstacle). The hidden layer
    maps X -> X* (shadow_transform, step 4); T_k = |X* ^ W_k| / |X* v W_k| (eqs.
    6-8) is both choice and match: the best neuron (eq. 9) is triggered if
    T >= rho (step 11), else a new neuron is made (step 12) with W = X* (eq. 10);
    a triggered neuron learns (eqs. 11-14; update="text" moves W toward X* at
    rate beta, update="printed" applies eqs. 11-13 as printed). ``fit`` runs the
    initiation (CCS, eqs. 3-5, at most c_max centres) and the training phase;
    ``learn`` is the working mode, which keeps learning and may create classes.

    registration="centroid" (beyond the paper, see docs/paper-readings.md) places
    each structure with its centroid at the centre of a (2n-1, 2m-1) frame before
    shadowing, so a translated structure has exactly the X* of its original.
    """

    _KIND = _SHADOWED
    _PARAMS_BEFORE_THEY_EXISTED = {'registration': 'none'}
    #: 'auto', 'numba' or 'numpy': who computes (core/art_numpy.py: the rule; same results).
    #: Not a parameter of the network (not in its state): set it on a network or the class.
    backend = 'auto'

    def __init__(self, rho: float = 0.5, beta: float = 0.03, c_max: int = 256,
                 shadow_depth: int = 3, shadow_decay: float = 0.6, first_centre: str = 'min',
                 update: str = 'text', shadow_metric: str = 'chessboard',
                 polarity: str = 'minority', registration: str = 'none'):
        super().__init__()
        self.rho = _check_unit('rho', rho, False, False)            # similarity coefficient
        self.beta = _check_unit('beta', beta, True, False)          # learning rate
        if isinstance(c_max, bool) or not isinstance(c_max, (int, np.integer)) or c_max < 1:
            raise ValueError(f'c_max must be an integer >= 1, got {c_max!r}')
        self.c_max = int(c_max)                                     # C_max, step 1
        check_shadow_params(shadow_depth, shadow_decay, shadow_metric)
        self.shadow_depth = int(shadow_depth)
        self.shadow_decay = float(shadow_decay)
        self.shadow_metric = str(shadow_metric)
        self._table = level_table(self.shadow_depth, self.shadow_decay)   # X* of each level
        if first_centre not in ('min', 'max'):
            raise ValueError(f"first_centre must be 'min' or 'max', got {first_centre!r}")
        self.first_centre = first_centre
        if update not in _UPDATES:
            raise ValueError(f'update must be one of {_UPDATES}, got {update!r}')
        self.update = update
        if polarity not in _POLARITIES:
            raise ValueError(f'polarity must be one of {_POLARITIES}, got {polarity!r}')
        self.polarity = polarity
        if registration not in _REGISTRATIONS:
            raise ValueError(f'registration must be one of {_REGISTRATIONS}, got {registration!r}')
        self.registration = registration
        self.input_shape: tuple[int, int] | None = None
        self.centres_ = np.zeros(0, dtype=np.int64)

    def _params(self) -> dict:
        return {'rho': self.rho, 'beta': self.beta, 'c_max': self.c_max,
                'shadow_depth': self.shadow_depth, 'shadow_decay': self.shadow_decay,
                'first_centre': self.first_centre, 'update': self.update,
                'shadow_metric': self.shadow_metric, 'polarity': self.polarity,
                'registration': self.registration}

    def _kernel_args(self):
        return 0.0, self.rho, self.beta, self.update == 'printed'

    def _weight_max(self) -> float:
        return 1.0 + self.beta if self.update == 'printed' else 1.0

    _TILE = 4

    def frame_shape(self, shape: tuple[int, int] | None = None) -> tuple[int, int] | None:
        """
        Return the shape of the hidden layer's matrices.

        Shape of the hidden layer's matrices for (n, m) input: (n, m), or (2n-1, 2m-1)
        with registration="centroid".
        """
        shape = self.input_shape if shape is None else shape
        if shape is None or self.registration == 'none':
            return shape
        return (2 * shape[0] - 1, 2 * shape[1] - 1)

    def _blocks(self, d: int) -> np.ndarray:
        """
        Return the tiles of the input matrix that the kernel bounds.

        _TILE x _TILE tiles of the input matrix: the kernel's bounds stay tight for
        structures that do not overlap.
        """
        frame = self.frame_shape()
        if frame is None or frame[0] * frame[1] != d:
            return super()._blocks(d)
        return _tiles(*frame, self._TILE, self._TILE)

    def _coarse(self, nbf: int) -> np.ndarray:
        """4 x 4 groups of the tiles (16 x 16 cells) as the coarse level."""
        frame = self.frame_shape()
        nt = None if frame is None else (-(-frame[0] // self._TILE), -(-frame[1] // self._TILE))
        if nbf < self._MIN_COARSE or nt is None or nt[0] * nt[1] != nbf:
            return super()._coarse(nbf)
        return _tiles(nt[0], nt[1], 4, 4)

    def structure(self, X) -> np.ndarray:
        """
        Return the cells the hidden layer shadows.

        The cells the hidden layer shadows: the obstacles, or (polarity="minority") whichever
        of obstacle/free is in the minority of each matrix (density > 1/2 is inverted); with
        registration="centroid", centred in the larger frame (register_centroid).
        """
        X = np.asarray(X).astype(bool)
        flat = X.reshape((-1,) + X.shape[-2:])
        if self.polarity == 'minority':
            dense = flat.reshape(flat.shape[0], -1).mean(axis=1) > 0.5
            flat = flat ^ dense[:, None, None]
        if self.registration == 'centroid':
            flat = register_centroid(flat)
        return flat.reshape(X.shape[:-2] + flat.shape[-2:])

    def shadow(self, X) -> np.ndarray:
        """X -> X* with this network's polarity, registration, depth, decay and metric (step 4)."""
        return self._shadow_of(self.structure(X))

    def _shadow_of(self, S: np.ndarray) -> np.ndarray:
        """X* of matrices already passed through structure()."""
        return shadow_transform(S, self.shadow_depth, self.shadow_decay, self.shadow_metric)

    def _structure_and_shadow(self, Xb: np.ndarray, with_density: bool = False,
                              with_blocks: bool = False) -> tuple:
        """
        Return the structures and X* rows of validated binary maps in one pass.

        (structure(Xb), X* rows (P, d)) of validated binary maps, in one compiled pass
        for the chessboard and taxicab metrics (same values as structure() + shadow());
        with_density, also the structures' densities (ccs.density, eq. 3); with_blocks,
        also each row's block sums (_block_sums, taken while the row is in cache), its span
        of non-zero cells and its mass |X*| (for CCS and the kernel).
        """
        P, n, m = Xb.shape
        fn, fm = self.frame_shape((n, m))
        XB = _NO_BLOCKS
        spans = _NO_SPANS
        mass = np.empty(0, dtype=np.float64)
        if with_blocks:
            self._check_dim(fn * fm)
            XB = np.empty((P, self._WB.shape[1]), dtype=np.float64)
            spans = np.empty((P, 2), dtype=np.int64)
            mass = np.empty(P, dtype=np.float64)
        if self.shadow_metric == 'euclidean':
            S = self.structure(Xb)
            Xs = np.ascontiguousarray(self._shadow_of(S).reshape(S.shape[0], -1))
            dn = density(S)
            if with_blocks:
                _block_sums(Xs, self._bcell, self._bptr, self._cgrp, XB)
                spans = row_spans(Xs)
                mass = _row_sums(Xs)
        else:
            S = np.empty((P, fn, fm), dtype=np.bool_)
            Xs = np.empty((P, fn * fm), dtype=np.float64)
            dn = np.empty(P, dtype=np.float64)
            X8 = Xb.view(np.uint8) if Xb.dtype == np.bool_ else Xb
            args = (np.ascontiguousarray(X8), self.polarity == 'minority',
                    self.registration == 'centroid', self.shadow_depth,
                    self.shadow_metric == 'chessboard', self._table, S, Xs, dn)
            if with_blocks:
                big = _structure_and_blocks(*args, spans, mass, XB, self._bcell, self._bptr,
                                            self._cgrp, _NO_KEYS, 0)
            else:
                big = _structure_and_shadow(*args)
            if big:                              # _binary_maps left this check to the pass
                raise ValueError('ShadowedART input must hold only 0 and 1')
        return (S, Xs) + ((dn,) if with_density else ()) + \
            ((XB, spans, mass) if with_blocks else ())

    def _binary_maps(self, X: np.ndarray) -> np.ndarray:
        """Validate maps (shape; 0/1 values, for uint8 in _structure_and_shadow's pass)."""
        Xb = _binary(X, 2, 'ShadowedART input', self.shadow_metric == 'euclidean')
        shape = tuple(int(s) for s in Xb.shape[1:])
        if self.input_shape is None:
            self.input_shape = shape
        elif shape != self.input_shape:
            raise ValueError(
                f'input matrices are {shape}, the network was built for {self.input_shape}')
        return Xb

    def _prepare(self, X: np.ndarray) -> np.ndarray:
        if art_numpy.uses_numpy(self, X.shape[0] if X.ndim else 1):
            return art_numpy.prepare(self, X)
        return self._structure_and_shadow(self._binary_maps(X))[1]

    def _present(self, Xp: np.ndarray, learn: bool, exact_choice: bool = False, XB=None,
                 order=None, spans=None, hints=None):
        if art_numpy.uses_numpy(self, Xp.shape[0] if order is None else len(order)):
            return art_numpy.present(self, Xp, learn, order)
        return super()._present(Xp, learn, exact_choice, XB, order, spans, hints)

    def _restore_sums(self, n: int) -> None:
        if self.backend == 'numba':
            super()._restore_sums(n)
        else:                       # bounds only, usable by both backends: no kernel to load
            art_numpy.restore_sums(self, n)

    def _one(self, x, learn: bool) -> Recognition:
        if learn and self._N == 0 and self.shadow_metric != 'euclidean':
            return self._first_class(x)
        return super()._one(x, learn)

    def _first_class(self, x) -> Recognition:
        """
        Learn an empty network's first sample in numpy: class 0 with W_0 = X* (eq. 10).

        With no neuron to choose, the first sample triggers none and makes class 0
        (step 12) whatever it is; its X* is the compiled pass's (structure() and
        shadow.dilated_levels give the same integers and the same table values), and
        W, |W|, the count and N are set as the kernel sets them (|W| only bounds T: any
        order of summing will do; the block sums are left stale, as below _MIN_BOUNDED).
        So a fresh recognizer answers its first classify without numba's start (0.2-0.3 s
        of CPU on the graph's first episode; the kernels load in a thread meanwhile).
        """
        Xb = self._binary_maps(np.asarray(x)[None])
        if Xb.size and Xb.view(np.uint8).max() > 1:   # what the compiled pass checks
            raise ValueError('ShadowedART input must hold only 0 and 1')
        S = self.structure(Xb)[0]
        xs = self._table[dilated_levels(S, self.shadow_depth,
                                        self.shadow_metric == 'chessboard')].ravel()
        self._check_dim(xs.size)
        self._W[0] = xs
        self._wsum[0] = xs.sum()
        self._WB[0, 0] = np.nan
        self._counts[0] = 1
        self._N = 1
        self.n_samples += 1
        return Recognition(class_id=0, choice=1.0, new_class=True, n_classes=1, learned=True)

    def fit(self, X) -> np.ndarray:
        """
        Run the initiation and training phases in batch.

        The initiation and training phases in batch; returns each sample's label.

        Steps 2-6: CCS picks at most c_max centres (order-free); steps 7-14: the
        centres are presented first; steps 8-15: then every sample in the given
        order. The label of a sample is the class it triggered in that pass.
        Chessboard and taxicab maps of at most 64 columns (frame): one compiled call
        (_fit_compiled); else, or in numpy (art_numpy.uses_numpy), step by step
        (_initiate, _present), with the same result.
        """
        Xb = self._binary_maps(np.asarray(X))
        P = Xb.shape[0]
        fn, fm = self.frame_shape(tuple(int(s) for s in Xb.shape[1:]))
        if P == 0 or self.shadow_metric == 'euclidean' or fm > 64 \
                or art_numpy.uses_numpy(self, P):
            Xs, XB, spans, hints = self._initiate(Xb)
            if Xs.shape[0] == 0:
                self.labels_ = np.zeros(0, dtype=np.int64)
                return self.labels_
            self.labels_ = self._present(Xs, True, XB=XB, spans=spans, hints=hints)[0]  # step 8
            return self.labels_
        self._check_dim(fn * fm, alloc=False)    # the compiled fit makes the weights
        X8 = Xb.view(np.uint8) if Xb.dtype == np.bool_ else Xb
        alpha, rho, beta, printed = self._kernel_args()
        big, centres, labels, W, wsum, WB, counts, N = _fit_compiled(
            np.ascontiguousarray(X8), self.polarity == 'minority', self.registration == 'centroid',
            self.shadow_depth, self.shadow_metric == 'chessboard', self._table, fn, fm, self._nb,
            self._bcell, self._bptr, self._cgrp, self.c_max, self.first_centre == 'min', rho, beta,
            printed, self._TILE)
        if big:                                  # _binary_maps left this check to the pass
            if self._W.shape[1] != self._dim:    # a fresh network: its room, as _check_dim's
                self._alloc(self._dim, self._INITIAL_CAPACITY)
            raise ValueError('ShadowedART input must hold only 0 and 1')
        self.centres_ = centres
        self._W, self._wsum, self._WB, self._counts, self._N = W, wsum, WB, counts, int(N)
        self.n_samples = len(centres) + P        # steps 7 and 8
        self.labels_ = labels
        return labels

    def initiate(self, X) -> np.ndarray:
        """
        Run the initiation phase alone (steps 2-7).

        The initiation phase alone (steps 2-7): forget everything, let CCS pick at most
        c_max of the samples X as centres and present them; returns the centres' indices.

        The training phase (step 8) then presents the samples one by one: in the robot,
        one per training episode (working-mode ``learn``), so the episodes' classes come
        from a network that the most distinctive structures initiated, whatever their order.
        """
        self._initiate(X)
        return self.centres_.copy()

    def _initiate(self, X) -> tuple:
        """Run steps 2-7; return every X* (flattened), block sums, spans and step 8 hints."""
        Xb = self._binary_maps(np.asarray(X))
        P = Xb.shape[0]
        if P == 0:
            self.reset()
            self.centres_ = np.zeros(0, dtype=np.int64)
            return self._structure_and_shadow(Xb)[1], None, None, None
        if art_numpy.uses_numpy(self, P):
            return art_numpy.initiate(self, Xb), None, None, None
        S, Xs, dn, XB, spans, mass = self._structure_and_shadow(Xb, True, True)  # step 4
        self.centres_ = seek_cluster_centres(S, Xs, self.c_max, self.first_centre,
                                             dn, spans, mass)                    # steps 3-6
        # the input is valid: forget the old classes, with room for a class per presentation
        # of steps 7-8 at once (growing by doubling would copy the weights each time)
        self.reset(len(self.centres_) + P)
        step7 = self._present(Xs, True, XB=XB, order=self.centres_, spans=spans)[0]  # step 7
        hints = np.full(P, -1, dtype=np.int64)   # step 8 scores first a centre's own class
        hints[self.centres_] = step7
        return Xs, XB, spans, hints

    def _extra_state(self) -> dict:
        return {'input_shape': [] if self.input_shape is None else list(self.input_shape)}

    def _load_extra(self, state: dict) -> None:
        shape = state.get('input_shape', [])
        if not isinstance(shape, (list, tuple)) or len(shape) not in (0, 2) \
                or not all(isinstance(s, (int, np.integer)) and not isinstance(s, bool) and s >= 1
                           for s in shape):
            raise ValueError(f'state input_shape must be [] or [n, m], got {shape!r}')
        dim = state['dim']
        if shape:
            frame = self.frame_shape((int(shape[0]), int(shape[1])))
            if frame[0] * frame[1] != dim:
                raise ValueError(f'state input_shape {list(shape)} does not match dim {dim} '
                                 f'(registration {self.registration!r})')
            self.input_shape = (int(shape[0]), int(shape[1]))
        elif dim != -1:
            raise ValueError('state has an input size (dim) but no input_shape')
