# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Cluster-centre seeking, the initiation phase of the modified fuzzy ART (sec. 3.2.2, eqs. 3-5).

The first centre is the matrix of minimum density (eq. 3; the text after it
says maximum, available as ``first="max"``); each next centre is the matrix of
minimum relative similarity S_p to the centres found so far (eqs. 4-5), until
C_max centres exist or no candidate remains. Ties are broken by the
lexicographic order of the binary matrices, never by their position in the
input, so the centres do not depend on the order of the samples.
"""

from __future__ import annotations

import math

import numpy as np

from .jit import njit

_TIE = 1e-12   # relative tolerance under which two S_p (or densities) count as equal
_DENSE_BYTES = 1 << 24   # X* larger than this (16 MB): CCS scatters from X*'s non-zero cells
_SPARSE_D = 1024         # rows this long and at most this full: float32 refreshes from the
_SPARSE_FILL = 0.3       # non-zero cells (less memory traffic than the dense rows)
_RUN32 = 32              # float32 refreshes run over whole runs of this many cells


def density(X: np.ndarray) -> np.ndarray:
    """dn_p = sum_ij x_p,ij, the number of obstacle cells of each matrix (eq. 3)."""
    X = np.asarray(X)
    return X.reshape(X.shape[0], -1).sum(axis=1, dtype=np.float64)


def relative_similarity(Xs: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """
    S_p = sum_l sum_ij x*_p,ij y_l,ij / (C sum_ij x*_p,ij) (eq. 4) for every row of Xs.

    Xs: (P, ...) shadowed matrices, centres: (C, ...) centre matrices Y_l.
    A matrix with no mass (all zeros) gets S_p = +inf (it is never a most distinct sample).
    """
    P = Xs.shape[0]
    xs = Xs.reshape(P, -1)
    ysum = np.asarray(centres).reshape(len(centres), -1).sum(axis=0)
    C = len(centres)
    mass = xs.sum(axis=1)
    with np.errstate(divide='ignore', invalid='ignore'):
        s = (xs @ ysum) / (C * mass)
    s[mass == 0] = np.inf
    return s


def canonical_rank(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """
    (rank, group): lexicographic rank of each binary matrix and an id shared by identical ones.

    Identical matrices get consecutive ranks in their input order; groups are numbered
    in lexicographic order (of the row-major cells, as bytes of the bit-packed matrix).
    """
    P = X.shape[0]
    flat = np.ascontiguousarray(np.asarray(X).reshape(P, math.prod(X.shape[1:])))
    if flat.shape[1] == 0 or P == 0:                    # empty matrices: all identical
        return np.arange(P, dtype=np.int64), np.zeros(P, dtype=np.int64)
    if flat.dtype != np.bool_:
        flat = flat.astype(bool)
    packed = np.ascontiguousarray(np.packbits(flat, axis=1))   # the first cell: highest bit
    # each packed row as one opaque value: numpy orders them as their bytes (memcmp), which
    # is the order of the rows' cells; stable: ties keep the input order
    order = np.argsort(packed.view(np.dtype((np.void, packed.shape[1]))).ravel(), kind='stable')
    rank = np.empty(P, dtype=np.int64)
    rank[order] = np.arange(P)
    ordered = packed[order]                   # a group starts where the packed row changes
    change = np.concatenate([[0], np.any(ordered[1:] != ordered[:-1], axis=1)])
    group = np.empty(P, dtype=np.int64)
    group[order] = np.cumsum(change)
    return rank, group


@njit(cache=True, nogil=True)
def rank_of_bit_rows(bits, width=64):
    """
    Return canonical_rank's (rank, group) of matrices given as bit rows (at most 64 columns).

    bits[p, r] holds row r of matrix p, cell c as bit c. The lexicographic order of the
    row-major cells (the first cell first) compares the rows in turn; at the first rows
    that differ, the matrix with a 1 at their first differing cell (the lowest set bit of
    their xor) is the greater. Identical matrices keep their input order; groups as in
    canonical_rank. For a compiled fit, which has the rows from the shadow pass (no
    packbits, no sort in numpy).

    width: the matrices' columns (bits above it are 0). When the row count fits beside
    them in 64 bits, the order is first that of one integer per matrix, its first non-zero
    row reversed (cell 0 highest) under the rows left from it (a later first non-zero row
    is the lesser matrix): a stable sort of integers, then the few runs of equal integers
    sorted by the whole rows (_bit_rows_cmp). Else a stable merge sort by _bit_rows_cmp.
    """
    P, n = bits.shape
    order = np.arange(P)
    head = np.zeros(P, dtype=np.uint64)          # (merge sort: all equal)
    if width + _bit_length(n) <= 64:
        for p in range(P):
            r = 0
            while r < n and bits[p, r] == 0:
                r += 1
            row = bits[p, r] if r < n else np.uint64(0)
            rev = np.uint64(0)
            for c in range(width):               # cell 0 the highest bit
                rev = (rev << np.uint64(1)) | ((row >> np.uint64(c)) & np.uint64(1))
            head[p] = (np.uint64(n - r) << np.uint64(width)) | rev
        order = np.argsort(head, kind='mergesort')   # stable: input order among equals
        t = 0
        while t < P:                             # runs of equal heads: by the whole rows
            e = t + 1
            while e < P and head[order[e]] == head[order[t]]:
                e += 1
            for a in range(t + 1, e):            # insertion sort: stable, runs are short
                v = order[a]
                b = a - 1
                while b >= t and _bit_rows_cmp(bits, order[b], v) > 0:
                    order[b + 1] = order[b]
                    b -= 1
                order[b + 1] = v
            t = e
    else:
        tmp = np.empty(P, dtype=np.int64)
        width_ = 1
        while width_ < P:                        # bottom-up merge sort: stable
            for lo in range(0, P, 2 * width_):
                mid = min(lo + width_, P)
                hi = min(lo + 2 * width_, P)
                a = lo
                b = mid
                for t in range(lo, hi):
                    if a < mid and (b >= hi or _bit_rows_cmp(bits, order[a], order[b]) <= 0):
                        tmp[t] = order[a]
                        a += 1
                    else:
                        tmp[t] = order[b]
                        b += 1
            order, tmp = tmp, order
            width_ *= 2
    rank = np.empty(P, dtype=np.int64)
    group = np.empty(P, dtype=np.int64)
    g = -1
    for t in range(P):
        i = order[t]
        rank[i] = t
        if t == 0 or head[order[t - 1]] != head[i] or _bit_rows_cmp(bits, order[t - 1], i) != 0:
            g += 1
        group[i] = g
    return rank, group


@njit(cache=True, nogil=True)
def _bit_length(n):
    """Return the bits needed to write n >= 0."""
    b = 0
    while n > 0:
        n >>= 1
        b += 1
    return b


@njit(cache=True, nogil=True)
def _bit_rows_cmp(bits, a, b):
    """Return -1, 0 or 1: matrix a before, equal to or after matrix b (rank_of_bit_rows)."""
    for r in range(bits.shape[1]):
        x = bits[a, r]
        y = bits[b, r]
        if x != y:
            diff = x ^ y
            low = diff & (~diff + np.uint64(1))
            return 1 if x & low else -1
    return 0


@njit(cache=True, nogil=True)
def seek_compiled(xs, dn, spans, mass, rank, group, c_max, first_min):
    """
    Return the centres of seek_cluster_centres from X*'s rows, inside a compiled fit.

    The same steps (eq. 3's first centre, then _seek or, for large X*, _seek_scatter) for
    a caller that has the structures' densities, X*'s spans and masses and the canonical
    ranks already (ShadowedART's compiled fit).
    """
    P = xs.shape[0]
    c0 = _pick_compiled(dn, rank, first_min, _TIE)                     # eq. 3
    n_max = min(c_max, P)
    if xs.shape[0] * xs.shape[1] * 8 > _DENSE_BYTES:
        return _seek_scatter(xs, mass, rank, group, c0, n_max, _TIE)
    return _seek(xs, mass, rank, group, c0, n_max, _TIE, spans)


def _pick(values: np.ndarray, rank: np.ndarray, mode: str) -> int:
    """Index of the min (or max) value; near-ties go to the lexicographically first matrix."""
    return int(_pick_compiled(np.ascontiguousarray(values, dtype=np.float64), rank,
                              mode == 'min', _TIE))


@njit(cache=True, nogil=True)
def _pick_compiled(values, rank, lowest, tie):
    """_pick: the same candidates (finite values within tie of the best, else every non-NaN)."""
    best = np.inf if lowest else -np.inf
    any_finite = False
    for i in range(values.shape[0]):
        v = values[i]
        if np.isfinite(v):
            any_finite = True
            if (lowest and v < best) or (not lowest and v > best):
                best = v
    tol = tie * max(1.0, abs(best))
    p = -1
    for i in range(values.shape[0]):
        v = values[i]
        if any_finite:
            ok = np.isfinite(v) and abs(v - best) <= tol
        else:
            ok = not np.isnan(v)
        if ok and (p < 0 or rank[i] < rank[p]):
            p = i
    return p


@njit(cache=True, nogil=True, fastmath={'reassoc', 'contract'})
def _dot(a, b):
    """Return a . b, the sum reassociated (SIMD); rounding differs from a plain sum by ~1e-16."""
    s = 0.0
    for j in range(a.shape[0]):
        s += a[j] * b[j]
    return s


@njit(cache=True, nogil=True, fastmath={'reassoc', 'contract'})
def _row_dot32(X, i, y, a, b):
    """
    Return X[i, a:b] . y[a:b] in float32, reassociated (SIMD); a filter only (see _seek).

    Contracted (fused multiply-adds): a product added unrounded errs less than a rounded
    one, so _seek's rounding bound still holds.

    Indexed, not sliced (numba updates a slice's reference count atomically), with unsigned
    indices (no negative-index wraparound, so contiguous SIMD loads rather than gathers).
    """
    s = np.float32(0.0)
    j = np.uint64(a)
    while j < np.uint64(b):
        s += X[np.uint64(i), j] * y[j]
        j += np.uint64(1)
    return s


@njit(cache=True, nogil=True, fastmath={'reassoc', 'contract'})
def _run_dot32(F, o, y, a, b):
    """Return F[o:o + b - a] . y[a:b] in float32 (a row packed from o), as _row_dot32."""
    s = np.float32(0.0)
    k = np.uint64(o)
    j = np.uint64(a)
    while j < np.uint64(b):
        s += F[k] * y[j]
        k += np.uint64(1)
        j += np.uint64(1)
    return s


@njit(cache=True, nogil=True, fastmath={'reassoc', 'contract'})
def _row_dot64(X, i, y, a, b):
    """Return X[i, a:b] . y[a:b], reassociated (SIMD), indexed and unsigned as _row_dot32."""
    s = 0.0
    j = np.uint64(a)
    while j < np.uint64(b):
        s += X[np.uint64(i), j] * y[j]
        j += np.uint64(1)
    return s


@njit(cache=True, nogil=True, fastmath={'reassoc'})
def _sparse_dot32(idx, val, a, b, y):
    """Return sum_t val[t] y[idx[t]] over t in [a, b) in float32, reassociated; a filter."""
    s = np.float32(0.0)
    t = np.uint64(a)                             # unsigned, indexed (as _row_dot32)
    while t < np.uint64(b):
        s += val[t] * y[idx[t]]
        t += np.uint64(1)
    return s


@njit(cache=True, nogil=True)
def _approx(i, ptr, idx, val, y32):
    """Return the float32 dot product of sample i's X* (sparse rows) with y32."""
    return np.float64(_sparse_dot32(idx, val, ptr[i], ptr[i + 1], y32))


@njit(cache=True, nogil=True)
def _nonzeros32(xs, spans, ptr, limit):
    """
    Return (idx, val, nnz): xs's non-zero cells row by row (CSR, ptr filled), val in float32.

    Only each row's span (row_spans: outside it the row is 0) is read. Branch-free: every
    cell is written and the position advances only past a non-zero one (the rows' zero
    pattern is data, a branch on it mispredicts). Stops counting once the row reaching
    `limit` cells is done (the caller then takes the dense rows).
    """
    P, d = xs.shape
    idx = np.empty(min(P * d, limit + d), dtype=np.int32)
    val = np.empty(idx.shape[0], dtype=np.float32)
    t = 0
    for i in range(P):
        if t + d > idx.shape[0]:
            return idx, val, limit + d
        for j in range(spans[i, 0], spans[i, 1]):
            v = xs[i, j]
            idx[t] = j
            val[t] = v
            t += v != 0.0
        ptr[i + 1] = t
    return idx, val, t


@njit(cache=True, nogil=True)
def row_spans(xs):
    """
    Return (P, 2) int64: each row's cells [start, stop) from its first to its last non-zero.

    Cells outside add exactly 0 to a dot product with the row (all-zero rows: [0, 0)).
    """
    P, d = xs.shape
    out = np.zeros((P, 2), dtype=np.int64)
    for i in range(P):
        lo = 0
        while lo < d and xs[i, lo] == 0.0:
            lo += 1
        if lo == d:
            continue                             # no non-zero: [0, 0)
        hi = d
        while xs[i, hi - 1] == 0.0:
            hi -= 1
        out[i, 0] = lo
        out[i, 1] = hi
    return out


@njit(cache=True, nogil=True)
def _add_row(xs, up, a, b, ysum, y32):
    """
    ysum[a:b] += xs[up, a:b] and y32[a:b] = the new ysum[a:b] in float32 (_seek's centres).

    A function of its own, indexed and unsigned (as _row_dot32), so its loop is SIMD.
    """
    j = np.uint64(a)
    while j < np.uint64(b):
        v = ysum[j] + xs[up, j]
        ysum[j] = v
        y32[j] = v
        j += np.uint64(1)


@njit(cache=True, nogil=True)
def _seek(xs, mass, rank, group, first, n_max, tie, spans):
    """
    Pick the next centres (steps 5-6 repeated).

    Step 5-6 repeated: each next centre has the minimum S_p (eq. 4) over the samples not
    identical to a centre; near-ties (relative `tie`) go to the lowest rank.

    S_p needs x*_p . sum_l y_l (exact: _dot over the float64 rows and the float64 sum of
    the centres Y). fkey[t] is a lower bound of C S_p = x*_p . sum_l y_l / |x*_p|: dot
    products only grow as centres are added, so a stale one is a lower bound, and so is a
    float32 dot product shrunk by its rigorous rounding bound delta (the bound holds for any
    subset and order of the terms, so for long sparse rows only the non-zero cells are
    summed, and for the others only the cells of the row's span, spans[p]). Each step
    refreshes, in float32 (half the memory traffic), the samples whose bound lies under the
    least one's upper bound plus the tie tolerance, then exactly only those that can still
    be the minimum or tie with it: the picks are those of exact dot products everywhere.
    The free samples' state lives in arrays by position in the free list (fi, fgrp, fkey),
    so each step's passes read contiguous memory.
    """
    P, d = xs.shape
    # float32 copy of X*: (long sparse rows) their non-zero cells, else the dense rows
    ptr = np.zeros(P + 1, dtype=np.int64)
    sparse = d >= _SPARSE_D
    if sparse:
        idx, val, nnz = _nonzeros32(xs, spans, ptr, int(_SPARSE_FILL * P * d))
        sparse = nnz < _SPARSE_FILL * P * d
    else:
        idx = np.empty(0, dtype=np.int32)
        val = np.empty(0, dtype=np.float32)
    # dense rows: each span widened to whole runs of _RUN32 cells (the zeros added are exact),
    # so the float32 dot products run without a scalar remainder
    # packed back to back (xs32[o32[i]:] holds row i's run from sp32[i, 0]): the copy
    # written and kept in cache is the spans' cells only, about half of P d32
    d32 = -(-d // _RUN32) * _RUN32
    xs32 = np.empty(P * d32 if not sparse else 0, dtype=np.float32)
    sp32 = np.zeros((P, 2), dtype=np.int64)
    o32 = np.zeros(P, dtype=np.int64)
    if not sparse:
        t = np.uint64(0)
        for i in range(P):
            o32[i] = t
            a, b = spans[i, 0], spans[i, 1]
            if a == b:
                continue
            a32 = a // _RUN32 * _RUN32
            b32 = min(d32, -(-b // _RUN32) * _RUN32)
            sp32[i, 0] = a32
            sp32[i, 1] = b32
            ui = np.uint64(i)                    # unsigned, indexed: SIMD (as _row_dot32)
            j = np.uint64(a32)                   # X*'s cells outside [a, b) are 0: one
            while j < np.uint64(min(b32, d)):    # contiguous copy of the run's cells
                xs32[t] = xs[ui, j]
                t += np.uint64(1)
                j += np.uint64(1)
            while j < np.uint64(b32):            # beyond the last cell (d < d32): zeros
                xs32[t] = 0.0
                t += np.uint64(1)
                j += np.uint64(1)
    # float32 dot of n terms >= 0 (rounded inputs, any order) errs by <= (n + 2) u32 of it
    delta = (d32 + 8.0) * 2.0 ** -24 * 1.01
    lo_f = 1.0 - delta
    hi_f = 1.0 / (1.0 - 2.0 * delta)
    slack = 1.0 + 1e-14                          # the bounds' own multiplications rounded
    inv = np.empty(P, dtype=np.float64)
    for i in range(P):
        inv[i] = 1.0 / mass[i] if mass[i] != 0.0 else np.inf
    centres = np.empty(n_max, dtype=np.int64)
    fi = np.arange(P)                            # fi[:nf]: the free samples, in input order
    fgrp = group.copy()                          # their groups,
    fkey = np.zeros(P, dtype=np.float64)         # lower bounds of x*_p . ysum / |x*_p|
    for i in range(P):
        if mass[i] == 0.0:
            fkey[i] = np.inf                     # S_p = inf: never refreshed
    nf = P
    ysum = np.zeros(d, dtype=np.float64)         # sum_l y_l over the centres so far
    y32 = np.zeros(d32, dtype=np.float32)
    cand = np.empty(P + 1, dtype=np.int64)       # positions refreshed in float32 this step
    v32 = np.empty(P + 1, dtype=np.float64)      # their float32 dot products
    ex = np.empty(P, dtype=np.int64)             # positions refreshed exactly this step
    s = np.empty(P, dtype=np.float64)            # their S_p, by position
    p = first
    C = 0
    while True:
        centres[C] = p
        C += 1
        gp = group[p]
        up = np.uint64(p)
        _add_row(xs, up, spans[p, 0], spans[p, 1], ysum, y32)
        un = np.uint64(0)                        # unsigned indices: no wraparound code
        lo = -1
        key_lo = np.inf
        ut = np.uint64(0)
        while ut < np.uint64(nf):                # drop the centre's group; the least bound
            if fgrp[ut] != gp:
                k = fkey[ut]
                fi[un] = fi[ut]
                fgrp[un] = fgrp[ut]
                fkey[un] = k
                if k < key_lo:
                    lo = np.int64(un)
                    key_lo = k
                un += np.uint64(1)
            ut += np.uint64(1)
        nf = np.int64(un)
        if C >= n_max or nf == 0:
            break
        best = np.inf
        ne = 0
        if lo >= 0:
            # an upper bound of the minimum of C S_p: the float32 value of the least bound
            i = fi[lo]
            v = np.float64(_run_dot32(xs32, o32[i], y32, sp32[i, 0], sp32[i, 1])) \
                if not sparse else _approx(i, ptr, idx, val, y32)
            fkey[lo] = v * lo_f * inv[i]
            ub_min = v * hi_f * inv[i] * slack
            thr = (ub_min + 2.0 * tie * max(1.0, ub_min / C) * C) * slack
            cand[0] = lo
            unc = np.uint64(1)
            ulo = np.uint64(lo)
            ut = np.uint64(0)
            while ut < np.uint64(nf):            # all that may be under it, branch-free
                cand[unc] = ut
                unc += np.uint64((fkey[ut] <= thr) & (ut != ulo))
                ut += np.uint64(1)
            nc = np.int64(unc)
            for q in range(1, nc):               # their float32 refresh: nothing depends on
                i = fi[cand[q]]                  # one value before the next is started, so
                v32[q] = np.float64(_run_dot32(xs32, o32[i], y32, sp32[i, 0], sp32[i, 1])) \
                    if not sparse else _approx(i, ptr, idx, val, y32)   # the processor
            for q in range(1, nc):               # overlaps them (no mispredicted branch)
                t = cand[q]
                i = fi[t]
                v = v32[q]
                fkey[t] = v * lo_f * inv[i]
                u = v * hi_f * inv[i] * slack
                if u < ub_min:                   # the least upper bound: the threshold
                    ub_min = u
            thr = (ub_min + 2.0 * tie * max(1.0, ub_min / C) * C) * slack
            for q in range(nc):                  # exact refresh of those that may win or tie
                t = cand[q]
                if fkey[t] <= thr:
                    i = fi[t]
                    acc = _row_dot64(xs, i, ysum, spans[i, 0], spans[i, 1])
                    fkey[t] = acc * inv[i]
                    s[t] = acc / (C * mass[i])
                    ex[ne] = t
                    ne += 1
                    if s[t] < best:
                        best = s[t]
        p = -1
        if best < np.inf:
            tol = tie * max(1.0, abs(best))
            for q in range(ne):                  # eq. 5: S_min, near-ties to the lowest rank
                t = ex[q]
                i = fi[t]
                if abs(s[t] - best) <= tol and (p < 0 or rank[i] < rank[p]):
                    p = i
        else:
            for t in range(nf):                  # no mass left: the lowest rank
                i = fi[t]
                if p < 0 or rank[i] < rank[p]:
                    p = i
    return centres[:C].copy()


@njit(cache=True, nogil=True)
def _seek_scatter(xs, mass, rank, group, first, n_max, tie):
    """
    Seek centres like _seek, for large inputs (scattered dot products).

    _seek for large inputs, where streaming X* is memory bound: the dot products
    x*_p . sum_l y_l are kept for every sample and grow by x*_p . y_C for each new centre,
    scattered from a column-wise copy of X*'s non-zero cells (O(non-zeros of y_C's columns)).
    """
    P, d = xs.shape
    colptr = np.zeros(d + 1, dtype=np.int64)     # column-wise copy of X*'s non-zero cells
    for i in range(P):
        for j in range(d):
            if xs[i, j] != 0.0:
                colptr[j + 1] += 1
    for j in range(d):
        colptr[j + 1] += colptr[j]
    rows = np.empty(colptr[d], dtype=np.int32)
    vals = np.empty(colptr[d], dtype=np.float64)
    pos = colptr[:d].copy()
    for i in range(P):
        for j in range(d):
            v = xs[i, j]
            if v != 0.0:
                rows[pos[j]] = i
                vals[pos[j]] = v
                pos[j] += 1
    centres = np.empty(n_max, dtype=np.int64)
    free = np.ones(P, dtype=np.bool_)
    dots = np.zeros(P, dtype=np.float64)
    s = np.empty(P, dtype=np.float64)
    p = first
    C = 0
    while True:
        centres[C] = p
        C += 1
        n_free = 0
        gp = group[p]
        for i in range(P):
            if free[i] and group[i] == gp:
                free[i] = False
            if free[i]:
                n_free += 1
        if C >= n_max or n_free == 0:
            break
        y = xs[p]
        for j in range(d):
            if y[j] != 0.0:
                for t in range(colptr[j], colptr[j + 1]):
                    dots[rows[t]] += vals[t] * y[j]
        best = np.inf
        any_finite = False
        for i in range(P):
            if free[i]:
                v = dots[i] / (C * mass[i]) if mass[i] != 0.0 else np.inf   # eq. 4
                s[i] = v
                if v < np.inf:
                    any_finite = True
                    if v < best:
                        best = v
        tol = tie * max(1.0, abs(best))
        p = -1
        for i in range(P):                      # eq. 5: S_min, near-ties to the lowest rank
            if free[i] and (not any_finite or (s[i] < np.inf and abs(s[i] - best) <= tol)):
                if p < 0 or rank[i] < rank[p]:
                    p = i
    return centres[:C].copy()


def seek_cluster_centres(X: np.ndarray, Xs: np.ndarray, c_max: int,
                         first: str = 'min', dn: np.ndarray | None = None,
                         spans: np.ndarray | None = None,
                         mass: np.ndarray | None = None) -> np.ndarray:
    """
    Indicate of the cluster centres in the order they were found (eqs. 3-5).

    X: (P, n, m) binary matrices, Xs: their shadowed versions X* (step 4).
    Matrices identical to a centre are excluded (X*_p != Y_l, eq. 4).
    dn: density(X), spans: row_spans of X*'s rows, mass: their sums, if the caller has them.
    """
    if first not in ('min', 'max'):
        raise ValueError(f"first centre must be 'min' or 'max' density, got {first!r}")
    if int(c_max) < 1:
        raise ValueError(f'c_max must be >= 1, got {c_max!r}')
    P = X.shape[0]
    if P == 0:
        return np.zeros(0, dtype=np.int64)
    rank, group = canonical_rank(X)
    if dn is None:
        dn = density(X)                               # eq. 3
    c0 = _pick(dn, rank, first)
    xs = np.ascontiguousarray(Xs.reshape(P, -1), dtype=np.float64)
    if mass is None:
        mass = xs.sum(axis=1)
    if xs.nbytes > _DENSE_BYTES:
        return _seek_scatter(xs, mass, rank, group, c0, min(int(c_max), P), _TIE)
    if spans is None:
        spans = row_spans(xs)
    return _seek(xs, mass, rank, group, c0, min(int(c_max), P), _TIE, spans)
