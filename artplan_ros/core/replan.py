# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The replanning's Adaptive A* compiled: the same search as planner._a_star, on arrays.

Profiled on bench.scaling's worst worlds (seed 131 on 128x128, 257 on 256x256), the
replanning search was half of an episode (3.1 of 6.5 ms, 6.0 of 11.9 ms): the robot walks
down a wall it learns one cell a move, and each move's search re-expands the band of cells
beside it (44 and 84 searches). This module runs planner._descend, planner._a_star (with
Adaptive A*'s update, planner._learn) and the trace back of planner._link_way as one numba
kernel over arrays of a frame round the robot's memory (`SearchFrame`): step for step the
same expansions, ties, heap order, g values and learnt h, so the same way and the same
moves (test/core/test_replan_compiled.py compares whole episodes with the Python search).

The frame covers the search box (the known obstacles, robot, start and goal, plus one), so
it grows with what the robot knows, not with the map (the planner does not know the map);
it is enlarged with a margin when the box outgrows it. The planner keeps its Python dicts
(the way, its rest and the learnt h) as before: the frame mirrors the blocked cells (taken
in their learning order since the last search), the rest of the kept way and the learnt h.
"""

from __future__ import annotations

from itertools import chain
import threading

import numpy as np

from .jit import njit

_GM = (1 << 31) - 1         # g field: the heap orders (f, learnt-h bit, -g, push count)
_SEQ = (1 << 32) - 1


@njit(cache=True)
def _grow(a, n):
    b = np.empty(max(2 * a.shape[0], n), a.dtype)
    b[:a.shape[0]] = a
    return b


@njit(cache=True)
def _push(hi, lo, n, khi, klo):
    """Push (khi, klo) on the binary min-heap hi/lo of n entries (keys are unique)."""
    if n == hi.shape[0]:
        hi = _grow(hi, n + 1)
        lo = _grow(lo, n + 1)
    k = n
    while k > 0:
        p = (k - 1) >> 1
        if hi[p] < khi or (hi[p] == khi and lo[p] < klo):
            break
        hi[k] = hi[p]
        lo[k] = lo[p]
        k = p
    hi[k] = khi
    lo[k] = klo
    return hi, lo, n + 1


@njit(cache=True)
def _pop(hi, lo, n):
    """Pop the least entry of the heap hi/lo of n entries; return it and the new size."""
    rhi, rlo = hi[0], lo[0]
    n -= 1
    if n > 0:
        khi, klo = hi[n], lo[n]
        k = 0
        while True:
            c = 2 * k + 1
            if c >= n:
                break
            if c + 1 < n and (hi[c + 1] < hi[c] or (hi[c + 1] == hi[c] and lo[c + 1] < lo[c])):
                c += 1
            if khi < hi[c] or (khi == hi[c] and klo < lo[c]):
                break
            hi[k] = hi[c]
            lo[k] = lo[c]
            k = c
        hi[k] = khi
        lo[k] = klo
    return rhi, rlo, n


@njit(cache=True)
def search(pr, pc, gr, gc, r0, r1, c0, c1, R0, C0, W, cell, stamp):
    """
    Run planner._descend, then planner._a_star with learning, and trace the way back.

    A cell is the flat index i = (r - R0) * W + (c - C0) of the frame; `cell` holds six
    int32 fields per cell, cell[6 * i + k]: BLK 1 where known blocked, LH the learnt h + 1
    (0: none), TL the kept way's steps to the goal + 1 (0: not on it), GV and GS g and the
    stamp that makes it valid (`stamp` for the descent, stamp + 1 for A*), ES the stamp of
    an expanded cell. Writes Adaptive A*'s h := C* - g of the expanded cells into LH (as
    planner._learn), then traces the way from the tail cell reached back to the robot
    (planner._link_way's choice: straight on, else up, down, left, right, through cells
    whose g falls by one) and writes its steps to the goal into TL and LH (as
    planner._link_way). Returns (the tail cell reached or -1, the way's cells from the one
    after the tail cell to the robot as rows and columns, interleaved).
    """
    # --- planner._descend: the heap-free way where h is tight ---
    i = (pr - R0) * W + (pc - C0)
    h = cell[6 * i + LH] - 1 if cell[6 * i + LH] > 0 else abs(pr - gr) + abs(pc - gc)
    cell[6 * i + GS] = stamp
    cell[6 * i + GV] = 0
    cr, cc, g, sdr, sdc, step = pr, pc, 0, 0, 0, False
    end = -1
    st = stamp
    while True:
        if cell[6 * i + TL] > 0:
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
                lj = cell[6 * j + LH]
                hv = lj - 1 if lj > 0 else abs(nr - gr) + abs(nc - gc)
                if hv == h - 1 and cell[6 * j + BLK] == 0:
                    found = True
                    break
        if not found:
            break
        g += 1
        h -= 1
        cell[6 * j + GS] = stamp
        cell[6 * j + GV] = g
        cr, cc, sdr, sdc, step, i = cr + dr, cc + dc, dr, dc, True, j
    if end < 0:
        # --- planner._a_star, Adaptive A* ---
        st = stamp + 1
        ip = (pr - R0) * W + (pc - C0)
        cell[6 * ip + GS] = st
        cell[6 * ip + GV] = 0
        lp = cell[6 * ip + LH]
        h0 = lp - 1 if lp > 0 else abs(pr - gr) + abs(pc - gc)
        hi = np.empty(256, np.int64)
        lo = np.empty(256, np.int64)
        pushed = np.empty(256, np.int64)
        exp = np.empty(256, np.int64)
        hi[0] = h0 * 2
        lo[0] = _GM << 32
        n = 1
        pushed[0] = ip
        npushed = 1
        nexp = 0
        nxt = -1
        g = 0
        f_cur = 0
        c_star = -1
        while nxt >= 0 or n > 0:
            if nxt < 0:
                khi, klo, n = _pop(hi, lo, n)
                cur = pushed[klo & _SEQ]
                g = _GM - (klo >> 32)
                if g != cell[6 * cur + GV]:
                    continue                # stale: the cell was reached shorter
                f_cur = khi >> 1
            else:
                cur = nxt
                nxt = -1
                g = g + 1
            t = cell[6 * cur + TL]
            if t > 0:
                end = cur
                c_star = g + t - 1
                break
            if cell[6 * cur + ES] != st:
                cell[6 * cur + ES] = st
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
                b = 6 * ((nr - R0) * W + (nc - C0))
                if cell[b + BLK] != 0 or (cell[b + GS] == st and cell[b + GV] <= g1):
                    continue
                cell[b + GS] = st
                cell[b + GV] = g1
                lj = cell[b + LH]
                if lj == 0:
                    f = g1 + abs(nr - gr) + abs(nc - gc)
                    if f == f_cur and nxt < 0:
                        nxt = b // 6        # the least key: expanded without push and pop
                        continue
                    khi = f * 2
                else:
                    f = g1 + lj - 1
                    if f == f_cur and cell[b + TL] > 0:
                        end = b // 6
                        c_star = f
                        break
                    khi = f * 2 + 1
                if npushed == pushed.shape[0]:
                    pushed = _grow(pushed, npushed + 1)
                hi, lo, n = _push(hi, lo, n, khi, ((_GM - g1) << 32) | npushed)
                pushed[npushed] = b // 6
                npushed += 1
            if end >= 0:
                break
        if end < 0:
            return -1, np.empty(0, np.int64)
        for k in range(nexp):               # planner._learn: h(s) := C* - g(s)
            c = exp[k]
            cell[6 * c + LH] = c_star - cell[6 * c + GV] + 1
    # --- planner._link_way's trace back (through any cell with a g of this search) ---
    out = np.empty(64, np.int64)
    k = 0
    cur = end
    cr = cur // W + R0
    cc = cur % W + C0
    d = cell[6 * end + TL]                  # steps to the goal + 1, at the tail cell
    dr = dc = 0
    step = False
    H = cell.shape[0] // (6 * W)
    while not (cr == pr and cc == pc):
        want = cell[6 * cur + GV] - 1
        nb = -1
        if step:
            nr, nc = cr + dr, cc + dc
            if 0 <= nr - R0 < H and 0 <= nc - C0 < W:
                j = (nr - R0) * W + (nc - C0)
                if cell[6 * j + GS] == st and cell[6 * j + GV] == want:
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
                    if cell[6 * j + GS] == st and cell[6 * j + GV] == want:
                        nb = j
                        break
            step = True
        cur = nb
        cr, cc = cr + dr, cc + dc
        d += 1
        cell[6 * cur + TL] = d
        cell[6 * cur + LH] = d
        if k + 2 > out.shape[0]:
            out = _grow(out, k + 2)
        out[k] = cr
        out[k + 1] = cc
        k += 2
    return end, out[:k]


BLK, LH, TL, GV, GS, ES = range(6)          # the fields of a cell in SearchFrame.cell
_SPARE: list = []                           # a finished frame's memory (SearchFrame._zeros)
_SPARE_LOCK = threading.Lock()


@njit(cache=True)
def _forward_first(rc, sr, sc, gr, gc):
    """
    Return plans.forward_first_path's path over the free cells `rc` (rows, columns interleaved).

    The breadth-first distances to the goal over the free cells (a frame of their bounding
    box and a ring of one, so every neighbour has a place), then the walk from the start
    that takes, at each step, the first neighbour one step nearer in plans._PREFS's order:
    forward, the last step, then forward, backward, left, right. Rows and columns of the
    path interleaved, empty where the start has no way to the goal.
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
        return np.empty(0, np.int64)
    k = dist[s]
    out = np.empty(2 * (k + 1), np.int64)
    out[0], out[1] = sr, sc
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
        out[2 * i] = cur // W + R0
        out[2 * i + 1] = cur % W + C0
    return out


def forward_first_path(free: set, start, goal) -> list | None:
    """Return the path plans.forward_first_path finds (the same one), compiled."""
    if start not in free or goal not in free:
        return None
    rc = np.fromiter(chain.from_iterable(free), np.int64, 2 * len(free))
    out = _forward_first(rc, start[0], start[1], goal[0], goal[1])
    if not out.shape[0]:
        return None
    v = out.tolist()
    return list(zip(v[::2], v[1::2]))


class SearchFrame:
    """
    The arrays the compiled search works on, round the planner's memory of one episode.

    Created at an episode's first replanning; `replan` is planner._replan_move's search
    and link step. The planner keeps its way and its rest as dicts, updated by `replan`
    exactly as planner._link_way updates them; the learnt h lives here (`learnt_h`).
    """

    def __init__(self):
        self.R0 = self.C0 = self.H = self.W = 0
        self.synced = 0                 # blocked cells (learning order) mirrored
        self.tail_ref = None            # the rest dict mirrored in TL
        self.stamp = 1                  # never reused in an episode (kept over enlargements)
        self.cell = np.zeros(0, np.int32)

    def _cover(self, r0: int, r1: int, c0: int, c1: int, blocked) -> None:
        """Make the frame hold the box (r0..r1, c0..c1) and a ring of one round it."""
        R0, C0, H, W = self.R0, self.C0, self.H, self.W
        if H and R0 < r0 and C0 < c0 and r1 < R0 + H - 1 and c1 < C0 + W - 1:
            return
        mr, mc = 8 + (r1 - r0) // 2, 8 + (c1 - c0) // 2     # room to grow: few enlargements
        nr0, nc0, nr1, nc1 = r0 - 1 - mr, c0 - 1 - mc, r1 + 1 + mr, c1 + 1 + mc
        if H:
            nr0, nc0 = min(nr0, R0), min(nc0, C0)
            nr1, nc1 = max(nr1, R0 + H - 1), max(nc1, C0 + W - 1)
        nh, nw = nr1 - nr0 + 1, nc1 - nc0 + 1
        new = self._zeros(nh * nw * 6)
        if H:
            new.reshape(nh, nw, 6)[R0 - nr0:R0 - nr0 + H, C0 - nc0:C0 - nc0 + W] = \
                self.cell.reshape(H, W, 6)
        self.cell, self.R0, self.C0, self.H, self.W = new, nr0, nc0, nh, nw
        if blocked.order:                   # the known blocked cells the old frame missed
            rc = np.array(blocked.order[:self.synced], np.int64).reshape(-1, 2) - (nr0, nc0)
            rc = rc[(rc[:, 0] >= 0) & (rc[:, 0] < nh) & (rc[:, 1] >= 0) & (rc[:, 1] < nw)]
            new[(rc[:, 0] * nw + rc[:, 1]) * 6 + BLK] = 1

    @staticmethod
    def _zeros(size: int) -> np.ndarray:
        """
        Return `size` int32 zeros, in the memory a finished frame left when it is large enough.

        A fresh frame of a 256x256 episode (0.8 MB) cost 0.4 ms in page faults on its first
        touches, about as much as all its searches; memory already in use is only cleared.
        """
        with _SPARE_LOCK:
            spare = _SPARE.pop() if _SPARE and _SPARE[-1].shape[0] >= size else None
        if spare is None:
            return np.zeros(size, np.int32)
        new = spare[:size]
        new.fill(0)
        return new

    def __del__(self):
        """Leave the frame's memory to the next frame (the larger one is kept)."""
        memory = self.cell if self.cell.base is None else self.cell.base
        if memory.shape[0]:
            with _SPARE_LOCK:
                if not _SPARE or _SPARE[-1].shape[0] < memory.shape[0]:
                    _SPARE[:] = [memory]

    def _sync(self, blocked) -> None:
        """Mark the blocked cells learnt since the last search (those in the frame)."""
        order = blocked.order
        if self.synced < len(order):
            R0, C0, H, W, cell = self.R0, self.C0, self.H, self.W, self.cell
            for r, c in order[self.synced:]:
                r -= R0
                c -= C0
                if 0 <= r < H and 0 <= c < W:
                    cell[(r * W + c) * 6] = 1
            self.synced = len(order)

    def _mirror(self, tail: dict) -> None:
        """Make TL the rest dict `tail` (a new dict: the old one's cells cleared first)."""
        if tail is self.tail_ref:
            return
        R0, C0, W, cell = self.R0, self.C0, self.W, self.cell
        if self.tail_ref is not None:
            for r, c in self.tail_ref:
                cell[((r - R0) * W + c - C0) * 6 + TL] = 0
        for (r, c), d in tail.items():
            cell[((r - R0) * W + c - C0) * 6 + TL] = d + 1
        self.tail_ref = tail

    def learnt_h(self) -> dict:
        """Return the learnt h as planner._a_star keeps it: {cell: h} where one is learnt."""
        lh = self.cell[LH::6]
        idx = np.flatnonzero(lh)
        return dict(zip(zip((idx // self.W + self.R0).tolist(), (idx % self.W + self.C0).tolist()),
                        (lh[idx] - 1).tolist()))

    def untail(self, cell) -> None:
        """Clear a cell the planner took out of the mirrored rest (the way cut)."""
        self.cell[((cell[0] - self.R0) * self.W + cell[1] - self.C0) * 6 + TL] = 0

    def replan(self, pos, tail: dict, head, way: dict, blocked, inside,
               goal) -> tuple[dict, dict]:
        """
        Return planner._link_way(pos, *planner._a_star(...), ...)'s (way, rest).

        ({}, {}) where the goal is unreachable, as planner._replan_move has it; the learnt h
        is kept in the frame (`learnt_h`), updated as planner._learn and planner._link_way
        update the planner's dict.
        """
        r0, r1, c0, c1 = inside.r0, inside.r1, inside.c0, inside.c1
        self._cover(r0, r1, c0, c1, blocked)
        self._sync(blocked)
        self._mirror(tail)
        R0, C0, W = self.R0, self.C0, self.W
        stamp = self.stamp
        self.stamp += 2
        end, out = search(pos[0], pos[1], goal[0], goal[1], r0, r1, c0, c1, R0, C0, W,
                          self.cell, stamp)
        if end < 0:
            return {}, {}
        end_cell = (end // W + R0, end % W + C0)
        cur = head                              # planner._link_way: drop up to `end`
        popped = []
        while cur != end_cell:
            nxt = way.pop(cur)
            del tail[cur]
            popped.append(cur)
            cur = nxt
        if out.shape[0]:
            v = out.tolist()
            cells = list(zip(v[::2], v[1::2]))
            base = tail[end_cell] + 1
            way.update(zip(cells, [end_cell] + cells[:-1]))
            tail.update(zip(cells, range(base, base + len(cells))))
        cell = self.cell
        for r, c in popped:                     # off the way (unless the new part has it)
            if (r, c) not in tail:
                cell[((r - R0) * W + c - C0) * 6 + TL] = 0
        return way, tail
