# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The replanning step and plan synthesis compiled: the same searches as planner.py, on arrays.

Profiled on bench.scaling's worst worlds (seed 131 on 128x128, 257 on 256x256), the
replanning search was half of an episode (3.1 of 6.5 ms, 6.0 of 11.9 ms): the robot walks
down a wall it learns one cell a move, and each move's search re-expands the band of cells
beside it (44 and 91 searches). `step` runs planner._replan_move as one numba kernel over
a frame round the robot's memory (`SearchFrame`): the check of newly known obstacles
against the kept way and its cut, planner._descend, planner._a_star with Adaptive A*'s
update (planner._learn) and planner._link_way; step for step the same expansions, ties,
heap order, g values, learnt h and kept way, so the same moves
(test/core/test_replan_compiled.py compares whole episodes with the Python search).
`forward_first_moves` is plans.forward_first_path's breadth-first search and walk (and
plans.moves_from_cells's coding of its path).

The frame covers the search box (the known obstacles, robot, start and goal, plus one), so
it grows with what the robot knows, not with the map (the planner does not know the map);
it is enlarged with a margin when the box outgrows it. The planner uses this module with
its parameter compile_replanning.
"""

from __future__ import annotations

from itertools import chain

import numpy as np

from .jit import njit
from .types import Direction, Move

_GM = (1 << 31) - 1         # g field: the heap orders (f, learnt-h bit, -g, push count)
_SEQ = (1 << 32) - 1
# The same order in one int64 key, (f * 2 + bit) << 42 | (_G1 - g) << 22 | push count,
# where the fields fit: f * 2 + bit < 4 x the frame's cells (g, and h, a Manhattan distance
# or a shortest way's length in the frame, which only grows, each below its cells), so
# frames below _NARROW_CELLS; a search that pushes _NARROW_PUSHES entries goes
# on with keys of two int64 (_widen). One comparison a sift step instead of up to three:
# `step` about 11 % faster on bench.scaling's worst worlds (2026-12-17).
_G1 = (1 << 20) - 1
_P1 = (1 << 22) - 1
_NARROW_CELLS = 1 << 19
_NARROW_PUSHES = 1 << 22


@njit(cache=True)
def _grow(a, n):
    b = np.empty(max(2 * a.shape[0], n), a.dtype)
    b[:a.shape[0]] = a
    return b


@njit(cache=True)
def _push(h, n, khi, klo):
    """
    Push the key (khi, klo) on the binary min-heap h of n keys (unique, room for one more).

    Keys of two int64, interleaved: key k is (h[2k], h[2k + 1]). The caller grows the array:
    a kernel that returns arrays pays numba's reference counts at every call (about 30 % of
    `step`'s time on bench.scaling's worst worlds, 2026-12-17), one that only writes to
    them does not.
    """
    k = n
    while k > 0:
        p = (k - 1) >> 1
        if h[2 * p] < khi or (h[2 * p] == khi and h[2 * p + 1] < klo):
            break
        h[2 * k] = h[2 * p]
        h[2 * k + 1] = h[2 * p + 1]
        k = p
    h[2 * k] = khi
    h[2 * k + 1] = klo


@njit(cache=True)
def _push1(h, n, key):
    """_push for keys of one int64 (room for one more)."""
    k = n
    while k > 0:
        p = (k - 1) >> 1
        if h[p] < key:
            break
        h[k] = h[p]
        k = p
    h[k] = key


@njit(cache=True)
def _pop1(h, n):
    """_pop for keys of one int64: return the least key and the new size."""
    r = h[0]
    n -= 1
    if n > 0:
        key = h[n]
        k = 0
        while True:
            c = 2 * k + 1
            if c >= n:
                break
            if c + 1 < n and h[c + 1] < h[c]:
                c += 1
            if key < h[c]:
                break
            h[k] = h[c]
            k = c
        h[k] = key
    return r, n


@njit(cache=True)
def _widen(h, n):
    """Return the n one-int64 keys of heap h as keys of two (_push's layout), the same heap."""
    w = np.empty(2 * h.shape[0], np.int64)
    for k in range(n):
        key = h[k]
        w[2 * k] = key >> 42
        w[2 * k + 1] = ((_GM - (_G1 - ((key >> 22) & _G1))) << 32) | (key & _P1)
    return w                                # the same order: still a heap


@njit(cache=True)
def _pop(h, n):
    """Pop the least key of the heap h of n keys of two int64; return it and the new size."""
    rhi, rlo = h[0], h[1]
    n -= 1
    if n > 0:
        khi, klo = h[2 * n], h[2 * n + 1]
        k = 0
        while True:
            c = 2 * k + 1
            if c >= n:
                break
            if c + 1 < n and (h[2 * c + 2] < h[2 * c] or (h[2 * c + 2] == h[2 * c]
                                                          and h[2 * c + 3] < h[2 * c + 1])):
                c += 1
            if khi < h[2 * c] or (khi == h[2 * c] and klo < h[2 * c + 1]):
                break
            h[2 * k] = h[2 * c]
            h[2 * k + 1] = h[2 * c + 1]
            k = c
        h[2 * k] = khi
        h[2 * k + 1] = klo
    return rhi, rlo, n


@njit(cache=True)
def _expand(gr, gc, r0, r1, c0, c1, R0, C0, W, cell, st, narrow, wide,
            h, n, pushed, npushed, exp, nexp, nxt, g, f_cur):
    """
    Run planner._a_star's loop (Adaptive A*) from the state given, to its end.

    `wide` None: the heap's keys are one int64 each (numba compiles that case on its own,
    with no test of it in the loop), and the loop stops (end -2) where the next cell's
    pushes could overflow the push count's field (`narrow`), so that _search goes on from
    that state with keys of two int64 (_widen); else (True) keys of two. The state:
    the heap of n entries, the cells pushed, the cells expanded (for planner._learn), the
    next cell to expand without push and pop (or -1), its g and the current f. Returns
    (the tail cell reached, -1 for none or -2 for stopped, C*, then the state).
    """
    c_star = -1
    while nxt >= 0 or n > 0:
        if wide is None and npushed + 4 > narrow:
            return -2, c_star, h, n, pushed, npushed, exp, nexp, nxt, g, f_cur
        if nxt < 0:
            if wide is None:
                key, n = _pop1(h, n)
                khi = key >> 42
                cur = pushed[key & _P1]
                g = _G1 - ((key >> 22) & _G1)
            else:
                khi, klo, n = _pop(h, n)
                cur = pushed[klo & _SEQ]
                g = _GM - (klo >> 32)
            if g != cell[NF * cur + GV]:
                continue                    # stale: the cell was reached shorter
            f_cur = khi >> 1
        else:
            cur = nxt
            nxt = -1
            g = g + 1
        t = cell[NF * cur + TL]
        if t > 0:
            return cur, g + t - 1, h, n, pushed, npushed, exp, nexp, nxt, g, f_cur
        if cell[NF * cur + ES] != st:
            cell[NF * cur + ES] = st
            if nexp == exp.shape[0]:
                exp = _grow(exp, nexp + 1)
            exp[nexp] = cur
            nexp += 1
        g1 = g + 1
        cr = cur // W + R0
        cc = cur % W + C0
        for k in range(4):
            if k == 0:
                nr, nc = cr, cc - 1
            elif k == 1:
                nr, nc = cr, cc + 1
            elif k == 2:
                nr, nc = cr - 1, cc
            else:
                nr, nc = cr + 1, cc
            if not (r0 <= nr <= r1 and c0 <= nc <= c1):
                continue
            b = NF * ((nr - R0) * W + (nc - C0))
            if cell[b + BLK] != 0 or (cell[b + GS] == st and cell[b + GV] <= g1):
                continue
            cell[b + GS] = st
            cell[b + GV] = g1
            lj = cell[b + LH]
            if lj == 0:
                f = g1 + abs(nr - gr) + abs(nc - gc)
                if f == f_cur and nxt < 0:
                    nxt = b // NF            # the least key: expanded without push and pop
                    continue
                khi = f * 2
            else:
                f = g1 + lj - 1
                if f == f_cur and cell[b + TL] > 0:
                    return b // NF, f, h, n, pushed, npushed, exp, nexp, nxt, g, f_cur
                khi = f * 2 + 1
            if npushed == pushed.shape[0]:
                pushed = _grow(pushed, npushed + 1)
            if wide is None:
                if n == h.shape[0]:
                    h = _grow(h, n + 1)
                _push1(h, n, khi << 42 | (_G1 - g1) << 22 | npushed)
            else:
                if 2 * n == h.shape[0]:
                    h = _grow(h, 2 * n + 2)
                _push(h, n, khi, ((_GM - g1) << 32) | npushed)
            n += 1
            pushed[npushed] = b // NF
            npushed += 1
    return -1, c_star, h, n, pushed, npushed, exp, nexp, nxt, g, f_cur


@njit(cache=True)
def _search(pr, pc, gr, gc, r0, r1, c0, c1, R0, C0, W, cell, stamp, narrow):
    """
    Run planner._descend, then planner._a_star with Adaptive A*'s update (planner._learn).

    A cell is the flat index i = (r - R0) * W + (c - C0) of the frame; `cell` holds NF
    int32 fields per cell, cell[NF * i + k] (SearchFrame). g values are valid where GS is
    `stamp` (the descent) or stamp + 1 (A*). `narrow`: the pushes whose heap keys are one
    int64 (then two: _widen). Returns (the tail cell reached or -1, the stamp of its g
    values).
    """
    # --- planner._descend: the heap-free way where h is tight ---
    i = (pr - R0) * W + (pc - C0)
    h = cell[NF * i + LH] - 1 if cell[NF * i + LH] > 0 else abs(pr - gr) + abs(pc - gc)
    cell[NF * i + GS] = stamp
    cell[NF * i + GV] = 0
    cr, cc, g, sdr, sdc, step = pr, pc, 0, 0, 0, False
    end = -1
    st = stamp
    while True:
        if cell[NF * i + TL] > 0:
            end = i
            break
        found = False
        dr = dc = j = 0
        for k in range(5):
            if k == 0:
                if not step:
                    continue
                dr, dc = sdr, sdc
            elif k == 1:
                dr, dc = 0, -1
            elif k == 2:
                dr, dc = 0, 1
            elif k == 3:
                dr, dc = -1, 0
            else:
                dr, dc = 1, 0
            nr, nc = cr + dr, cc + dc
            if r0 <= nr <= r1 and c0 <= nc <= c1:
                j = (nr - R0) * W + (nc - C0)
                lj = cell[NF * j + LH]
                hv = lj - 1 if lj > 0 else abs(nr - gr) + abs(nc - gc)
                if hv == h - 1 and cell[NF * j + BLK] == 0:
                    found = True
                    break
        if not found:
            break
        g += 1
        h -= 1
        cell[NF * j + GS] = stamp
        cell[NF * j + GV] = g
        cr, cc, sdr, sdc, step, i = cr + dr, cc + dc, dr, dc, True, j
    if end < 0:
        # --- planner._a_star, Adaptive A* ---
        st = stamp + 1
        ip = (pr - R0) * W + (pc - C0)
        cell[NF * ip + GS] = st
        cell[NF * ip + GV] = 0
        lp = cell[NF * ip + LH]
        h0 = lp - 1 if lp > 0 else abs(pr - gr) + abs(pc - gc)
        heap = np.empty(256, np.int64)
        pushed = np.empty(256, np.int64)
        exp = np.empty(256, np.int64)
        pushed[0] = ip
        heap[0] = (h0 * 2) << 42 | _G1 << 22    # the start's key, one int64
        if narrow > 0:
            out = _expand(gr, gc, r0, r1, c0, c1, R0, C0, W, cell, st, narrow, None,
                          heap, 1, pushed, 1, exp, 0, -1, 0, 0)
        else:
            out = (-2, -1, heap, 1, pushed, 1, exp, 0, -1, 0, 0)
        end, c_star, heap, n, pushed, npushed, exp, nexp, nxt, g, f_cur = out
        if end == -2:                       # keys of two int64 from here (or the start)
            end, c_star, heap, n, pushed, npushed, exp, nexp, nxt, g, f_cur = _expand(
                gr, gc, r0, r1, c0, c1, R0, C0, W, cell, st, narrow, True,
                _widen(heap, n), n, pushed, npushed, exp, nexp, nxt, g, f_cur)
        if end < 0:
            return -1, st
        for k in range(nexp):               # planner._learn: h(s) := C* - g(s)
            c = exp[k]
            cell[NF * c + LH] = c_star - cell[NF * c + GV] + 1
    return end, st


@njit(cache=True)
def _next(cell, i, W):
    """Return the next cell of the kept way after cell i (NX: 0 up, 1 down, 2 left, 3 right)."""
    d = cell[NF * i + NX]
    if d < 0:
        return -1
    return i + (-W, W, -1, 1)[d]


@njit(cache=True)
def _link(pr, pc, R0, C0, W, cell, end, st, head):
    """
    Run planner._link_way on the frame: the kept way cut from `head` to `end`, a new part linked.

    The way back from `end` through cells whose g (of stamp `st`) falls by one, straight on
    where it can, else up, down, left, right; each cell gets NX (its next cell's direction),
    TL and LH (its steps to the goal) as planner._link_way gives way, rest and learnt.
    """
    cur = head
    while cur != end:
        nxt = _next(cell, cur, W)
        cell[NF * cur + TL] = 0
        cur = nxt
    cur = end
    cr = cur // W + R0
    cc = cur % W + C0
    d = cell[NF * end + TL]                 # steps to the goal + 1, at the tail cell
    dr = dc = 0
    code = -1                               # the direction of the last step back
    H = cell.shape[0] // (NF * W)
    while not (cr == pr and cc == pc):
        want = cell[NF * cur + GV] - 1
        nb = -1
        if code >= 0:
            nr, nc = cr + dr, cc + dc
            if 0 <= nr - R0 < H and 0 <= nc - C0 < W:
                j = (nr - R0) * W + (nc - C0)
                if cell[NF * j + GS] == st and cell[NF * j + GV] == want:
                    nb = j
        if nb < 0:
            for m in range(4):
                if m == 0:
                    dr, dc = -1, 0
                elif m == 1:
                    dr, dc = 1, 0
                elif m == 2:
                    dr, dc = 0, -1
                else:
                    dr, dc = 0, 1
                nr, nc = cr + dr, cc + dc
                if 0 <= nr - R0 < H and 0 <= nc - C0 < W:
                    j = (nr - R0) * W + (nc - C0)
                    if cell[NF * j + GS] == st and cell[NF * j + GV] == want:
                        nb = j
                        code = m
                        break
        cell[NF * nb + NX] = (1, 0, 3, 2)[code]     # from nb back toward cur
        cur = nb
        cr, cc = cr + dr, cc + dc
        d += 1
        cell[NF * cur + TL] = d
        cell[NF * cur + LH] = d


@njit(cache=True)
def step(pr, pc, gr, gc, r0, r1, c0, c1, cell, new, nnew, meta, ff, fb, fl, fr):
    """
    Return planner._replan_move's move as (direction index or -1 for None, cells, searches).

    The kept way lives in the frame: TL > 0 marks its cells (their steps to the goal + 1)
    and NX the direction of their next cell (0 up, 1 down, 2 left, 3 right: Direction's F,
    B, L, R; -1 at the goal); meta = [a way is kept (the cache), the row and column of the
    cell its search began at, any cell has TL, searches so far, the frame's R0, C0 and W,
    the next stamp (two a call), the pushes a search keys in one int64 (0: two from the
    start; SearchFrame._cover)]. `new[:nnew]`: the cells
    learnt blocked since the last call that lie in the frame, marked blocked here (one
    write from Python less a cell); nnew < 0: none learnt at all. `searches`: meta[4] after
    the call (read from the tuple, not the array, by the caller).
    ff, fb, fl, fr: the sensor's free cells forward, backward, left, right. Step for step
    planner._replan_move: a new obstacle on the kept way cuts it up to the last one, a
    search from the robot links a new part in front of the rest (or a fresh way to the
    goal), and the move runs the way's first straight segment as far as the sensor shows
    free.
    """
    for k in range(nnew):
        cell[NF * new[k] + BLK] = 1
    R0, C0, W, stamp = meta[5], meta[6], meta[7], meta[8]
    meta[8] += 2
    ip = (pr - R0) * W + (pc - C0)
    valid = meta[0] == 1
    checked = nnew < 0
    fresh = True
    head = -1
    if valid and not checked and cell[NF * ip + TL] > 0:
        here = cell[NF * ip + TL] - 1
        cut = -1
        hit = False
        for k in range(nnew):
            t = cell[NF * new[k] + TL]
            if t > 0:
                hit = True
                if t - 1 <= here and (cut < 0 or t - 1 < cut):
                    cut = t - 1
        if hit:
            if cut < 0:
                cut = here
            cur = (meta[1] - R0) * W + (meta[2] - C0)
            while cur >= 0 and cell[NF * cur + TL] - 1 >= cut:     # up to the last obstacle
                nxt = _next(cell, cur, W)
                cell[NF * cur + TL] = 0
                cur = nxt
            head = cur
            fresh = False
            valid = False
        else:
            checked = True
    if not valid or not checked or cell[NF * ip + TL] == 0:
        if fresh:                           # a new way to the goal: the kept one dropped
            if meta[3]:
                for k in range(cell.shape[0] // NF):
                    cell[NF * k + TL] = 0
            g = (gr - R0) * W + (gc - C0)
            cell[NF * g + TL] = 1
            cell[NF * g + NX] = -1
            head = g
            meta[3] = 1
        end, st = _search(pr, pc, gr, gc, r0, r1, c0, c1, R0, C0, W, cell, stamp, meta[9])
        if end < 0:                         # no way: planner._replan_move keeps ({}, {})
            for k in range(cell.shape[0] // NF):
                cell[NF * k + TL] = 0
            meta[3] = 0
        else:
            _link(pr, pc, R0, C0, W, cell, end, st, head)
        meta[0] = 1
        meta[1] = pr
        meta[2] = pc
        meta[4] += 1
    if cell[NF * ip + TL] == 0:
        return -1, 0, meta[4]
    d = cell[NF * ip + NX]                  # the way's first step: F, B, L, R (0 up .. 3)
    if d < 0:
        return -1, 0, meta[4]
    delta = (-W, W, -1, 1)[d]
    limit = (ff, fb, fl, fr)[d]
    n = 0
    cur = ip
    while n < limit:                        # on while the way runs straight
        if cell[NF * cur + TL] == 0 or cell[NF * cur + NX] != d:
            break
        cur += delta
        n += 1
    return d, max(1, n), meta[4]


BLK, LH, TL, GV, GS, ES, NX = range(7)      # the fields of a cell in SearchFrame.cell
NF = 7
_SPARE: list = []                           # a finished frame's memory (SearchFrame._zeros)
_DIRECTIONS = tuple(Direction)              # by value: F, B, L, R


@njit(cache=True)
def _forward_first(rc, sr, sc, gr, gc):
    """
    Return plans.forward_first_path's path over the free cells `rc`, run-length coded.

    `rc`: rows and columns interleaved. The breadth-first distances to the goal over the
    free cells (a frame of their bounding box and a ring of one, so every neighbour has a
    place), then the walk from the start that takes, at each step, the first neighbour one
    step nearer in plans._PREFS's order: forward, the last step, then forward, backward,
    left, right. Returned as plans.moves_from_cells codes it: (Direction value, cells)
    pairs interleaved (not the cells: the plan needs only its moves, and a cell a step
    costs a Python tuple); [-1] where the start has no way to the goal.
    """
    n = rc.shape[0] // 2
    r0, r1, c0, c1 = rc[0], rc[0], rc[1], rc[1]
    for k in range(n):
        r, c = rc[2 * k], rc[2 * k + 1]
        r0, r1, c0, c1 = min(r0, r), max(r1, r), min(c0, c), max(c1, c)
    R0, C0, W = r0 - 1, c0 - 1, c1 - c0 + 3
    dist = np.full((r1 - r0 + 3) * W, -2, np.int32)     # -2: not free, -1: no distance yet
    for k in range(n):
        dist[(rc[2 * k] - R0) * W + rc[2 * k + 1] - C0] = -1
    s = (sr - R0) * W + sc - C0
    g = (gr - R0) * W + gc - C0
    queue = np.empty(n, np.int64)
    queue[0] = g
    dist[g] = 0
    head, tail = 0, 1
    while head < tail and dist[s] < 0:
        cur = queue[head]
        head += 1
        d = dist[cur] + 1
        for nb in (cur - W, cur + W, cur - 1, cur + 1):
            if dist[nb] == -1:
                dist[nb] = d
                queue[tail] = nb
                tail += 1
    if dist[s] < 0:
        return np.full(1, -1, np.int64)
    k = dist[s]
    runs = np.empty(2 * k, np.int64)
    m = 0
    cur, last = s, 0
    for i in range(1, k + 1):
        want = k - i
        for j in range(6):
            if j == 0 or j == 2:
                step = -W                   # forward
            elif j == 1:
                if last == 0:
                    continue
                step = last
            elif j == 3:
                step = W
            elif j == 4:
                step = -1
            else:
                step = 1
            if dist[cur + step] == want:
                cur, last = cur + step, step
                break
        d = 0 if step == -W else (1 if step == W else (2 if step == -1 else 3))   # F B L R
        if m and runs[2 * m - 2] == d:
            runs[2 * m - 1] += 1
        else:
            runs[2 * m] = d
            runs[2 * m + 1] = 1
            m += 1
    return runs[:2 * m]


def forward_first_moves(free: set, start, goal) -> list | None:
    """Return plans.moves_from_cells(plans.forward_first_path(...)): the same moves, compiled."""
    if start not in free or goal not in free:
        return None
    rc = np.fromiter(chain.from_iterable(free), np.int64, 2 * len(free))
    runs = _forward_first(rc, start[0], start[1], goal[0], goal[1]).tolist()
    if runs and runs[0] < 0:
        return None
    return [Move(_DIRECTIONS[d], n) for d, n in zip(runs[::2], runs[1::2])]


class SearchFrame:
    """
    The frame the compiled replanning works on, round the planner's memory of one episode.

    Created at an episode's first replanning; `move` is planner._replan_move. The kept
    way, its steps to the goal and the learnt h live here (`way`, `learnt_h` give them as
    the Python search keeps them).
    """

    def __init__(self):
        self.R0 = self.C0 = self.H = self.W = 0
        self.synced = 0                 # blocked cells (learning order) marked
        self.blocked = None             # the planner's set of them this frame mirrors
        self.cell = np.zeros(0, np.int32)
        self.meta = np.zeros(10, np.int64)  # step's state; stamps never reused in an episode
        self.meta[8] = 1
        self.new = np.zeros(16, np.int64)

    def _cover(self, r0: int, r1: int, c0: int, c1: int) -> None:
        """Make the frame hold the box (r0..r1, c0..c1) and a ring of one round it."""
        R0, C0, H, W = self.R0, self.C0, self.H, self.W
        mr = mc = 8 + (r1 - r0 + c1 - c0) // 8                # room to grow: few enlargements
        nr0, nc0, nr1, nc1 = r0 - 1 - mr, c0 - 1 - mc, r1 + 1 + mr, c1 + 1 + mc
        if H:
            nr0, nc0 = min(nr0, R0), min(nc0, C0)
            nr1, nc1 = max(nr1, R0 + H - 1), max(nc1, C0 + W - 1)
        nh, nw = nr1 - nr0 + 1, nc1 - nc0 + 1
        new = self._zeros(nh * nw * NF)
        if H:
            new.reshape(nh, nw, NF)[R0 - nr0:R0 - nr0 + H, C0 - nc0:C0 - nc0 + W] = \
                self.cell.reshape(H, W, NF)
        self.cell, self.R0, self.C0, self.H, self.W = new, nr0, nc0, nh, nw
        self.meta[5:8] = nr0, nc0, nw
        self.meta[9] = _NARROW_PUSHES if nh * nw < _NARROW_CELLS else 0   # heap keys (_search)
        # every blocked cell marked so far lay in the old frame (the box holds them all), so
        # the copy has them

    @staticmethod
    def _zeros(size: int) -> np.ndarray:
        """
        Return `size` int32 zeros, in the memory a finished frame left when it is large enough.

        A fresh frame of a 256x256 episode (0.8 MB) cost 0.4 ms in page faults on its first
        touches, about as much as all its searches; memory already in use is only cleared.
        """
        try:
            spare = _SPARE.pop()            # atomic: no lock that a __del__ could wait on
        except IndexError:
            spare = None
        if spare is None or spare.shape[0] < size:
            return np.zeros(size, np.int32)
        new = spare[:size]
        new.fill(0)
        return new

    def __del__(self):
        """Leave the frame's memory to the next frame (the larger one is kept)."""
        memory = self.cell if self.cell.base is None else self.cell.base
        kept = _SPARE[-1:]
        if memory.shape[0] and (not kept or kept[0].shape[0] < memory.shape[0]):
            _SPARE[:] = [memory]

    def move(self, pos, goal, start, blocked, reading) -> tuple[int, int, int]:
        """
        Return planner._replan_move's move as (Direction value, cells, searches so far).

        (-1, 0, searches) for None. The search box as planner._replan_move has it (known
        obstacles, goal, robot and start, plus one), the frame enlarged to hold it, the
        blocked cells learnt since the last call handed over; then one kernel call (`step`).
        """
        pr, pc = pos
        gr, gc = goal
        sr, sc = start
        b = blocked.bounds or (sr, sr, sc, sc)      # None: no cell known blocked
        # by comparisons: the eight min() and max() calls cost a microsecond and a half, a
        # third of this function at every replanning step
        r0 = b[0] if b[0] < sr else sr
        r0 = r0 if r0 < pr else pr
        r0 = (r0 if r0 < gr else gr) - 1
        r1 = b[1] if b[1] > sr else sr
        r1 = r1 if r1 > pr else pr
        r1 = (r1 if r1 > gr else gr) + 1
        c0 = b[2] if b[2] < sc else sc
        c0 = c0 if c0 < pc else pc
        c0 = (c0 if c0 < gc else gc) - 1
        c1 = b[3] if b[3] > sc else sc
        c1 = c1 if c1 > pc else pc
        c1 = (c1 if c1 > gc else gc) + 1
        R0, C0, H, W = self.R0, self.C0, self.H, self.W
        if not (H and R0 < r0 and C0 < c0 and r1 < R0 + H - 1 and c1 < C0 + W - 1):
            self._cover(r0, r1, c0, c1)
            R0, C0, H, W = self.R0, self.C0, self.H, self.W
        order = blocked.order
        nnew = -1                           # no cell learnt blocked since the last call
        if self.synced < len(order):
            fresh = order[self.synced:]
            if len(fresh) > self.new.shape[0]:
                self.new = np.zeros(2 * len(fresh), np.int64)
            new, nnew = self.new, 0
            for r, c in fresh:
                r -= R0
                c -= C0
                if 0 <= r < H and 0 <= c < W:
                    new[nnew] = r * W + c       # marked blocked by step
                    nnew += 1
            self.synced = len(order)
        return step(pr, pc, gr, gc, r0, r1, c0, c1, self.cell, self.new, nnew, self.meta,
                    reading.free_front, reading.free_back, reading.free_left, reading.free_right)

    def learnt_h(self) -> dict:
        """Return the learnt h as planner._a_star keeps it: {cell: h} where one is learnt."""
        lh = self.cell[LH::NF]
        idx = np.flatnonzero(lh)
        return dict(zip(zip((idx // self.W + self.R0).tolist(), (idx % self.W + self.C0).tolist()),
                        (lh[idx] - 1).tolist()))

    def way(self) -> tuple[dict, dict]:
        """Return the kept way as planner._replan_move keeps it: ({cell: next}, {cell: steps})."""
        tl = self.cell[TL::NF]
        idx = np.flatnonzero(tl)
        cells = list(zip((idx // self.W + self.R0).tolist(), (idx % self.W + self.C0).tolist()))
        steps = (tl[idx] - 1).tolist()
        nexts = [None if d < 0 else (r + (-1, 1, 0, 0)[d], c + (0, 0, -1, 1)[d])
                 for (r, c), d in zip(cells, self.cell[NX::NF][idx].tolist())]
        return dict(zip(cells, nexts)), dict(zip(cells, steps))
