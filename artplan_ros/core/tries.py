# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
An earlier turn past a pocket of a recalled plan (issue 16, point 1; eqs. 1 and 2).

A plan synthesised from a first, searching episode can go forward into a pocket (a cup
open toward the robot), sideways inside it and backward out before it goes on sideways
the same way: F(a) S(b) B(c) S(d). The robot then only knew the cells inside the pocket
free. On a later encounter it tries the earlier turn, F(a - c) S(b + d): sideways along
the row where the backward move would have ended, as the paper's "shorter side move or
an earlier turn" read as eq. 2's d(t+1) = f(s(t+1)). If the sensor shows that row blocked
before the side move's stored length, the robot goes back along it and follows the
stored plan from there as it was (the try costs only its way back). Eq. 1 decides at
commit whether the class's plan changes. The planner never sees the map: only its plan
and its sensor.
"""

from __future__ import annotations

from .types import Direction

F, B = Direction.FORWARD, Direction.BACKWARD


def find_pocket(queue) -> int | None:
    """
    Return the index of the first pocket F(a) S(b) B(c) S(d) in a plan queue, or None.

    `queue` holds [direction, stored length, cells moved, clearance] items, none started;
    a pocket is a forward move, a side move, a backward move shorter than the forward one
    and a side move the same way.
    """
    items = list(queue)
    for i in range(len(items) - 3):
        f, s, b, s2 = items[i:i + 4]
        if (f[0] == F and s[0] not in (F, B) and b[0] == B and s2[0] == s[0]
                and 0 < b[1] < f[1] and not (f[2] or s[2] or b[2] or s2[2])):
            return i
    return None


class PocketTry:
    """
    The earlier turn past one pocket of the plan being followed, and its way back.

    Made on the queue at the start of an episode (`apply`): the pocket's four moves are
    replaced by F(a - c) and S(b + d); `side` is that side move (the queue's own list),
    `backup` the original moves from the pocket on. When the side move is stopped before
    its stored length (`failed`), `restore` returns the move back along it and the queue
    the stored plan from where the turn began.
    """

    def __init__(self, queue, i: int):
        items = list(queue)
        f, s, b, s2 = items[i:i + 4]
        self.backup = [[f[0], b[1], 0, None], [s[0], s[1], 0, None], [b[0], b[1], 0, None],
                       [s2[0], s2[1], 0, None]]
        self.forward = [F, f[1] - b[1], 0, None]
        self.side = [s[0], s[1] + s2[1], 0, None]
        self.rest = items[i + 4:]
        self.head = items[:i]
        self.depth = b[1]
        self.active = True

    def apply(self) -> list:
        """Return the queue's items with the earlier turn in place of the pocket."""
        return self.head + [self.forward, self.side] + self.rest

    def failed(self, seg, free: int, free_front: int, far: int) -> bool:
        """
        Tell whether the earlier turn fails at `seg`, its side move (else False).

        It fails when the side move is stopped short (a wall), and before it starts when
        the sensor shows the way ahead blocked nearer than the plan's backward move c (or
        the far loop's range): the pocket is nearer than when the plan was learnt (another
        world that looks alike), so the turn would be made inside it.
        """
        if not self.active or seg is not self.side:
            return False
        if seg[2] == 0 and seg[3] is None:
            if free_front < min(self.depth, far):
                return True
        return free == 0 and seg[2] < seg[1]

    def restore(self, seg) -> tuple:
        """
        Return (direction, cells) of the way back and the stored plan's items from there.

        The side move went seg[2] cells: back as far, then the pocket's moves as stored
        (the rest of the forward move, the side, backward and side moves) and the rest.
        """
        self.active = False
        return (seg[0].opposite, seg[2]), self.backup + self.rest


def avoidance_index(view, cell, queue, to_goal: int, reach: int) -> tuple | None:
    """
    Return (index, view cell) of the plan's avoidance when the plan begins with an offset.

    The queue's moves laid out by their stored lengths from `cell` (the robot's cell in the
    structure view). When its first side moves only bring the robot onto the goal column
    (`to_goal` columns away) far short of the obstacle (none of the view's obstacles
    within `reach` rows ahead where they start), the next side move that starts with one
    within `reach` rows is the plan's avoidance: returned with its view cell, so that
    the re-targeting by the view (planner._retarget) is judged there, not at the offset.
    None when the plan's first side move is its avoidance, or no side move is found.
    """
    rows, cols = view.shape
    r, c = int(cell[0]), int(cell[1])
    off = 0
    for i, item in enumerate(queue):
        d, n = item[0], item[1]
        if not (0 <= r < rows and 0 <= c < cols):
            return None
        if d not in (F, B):
            if r > 0 and view[max(0, r - reach):r, c].any():
                return (i, (r, c)) if off else None
            off += n if d.delta[1] > 0 else -n
            if off != to_goal:
                return None                 # not an offset onto the goal column
        dr, dc = d.delta
        r, c = r + dr * n, c + dc * n
    return None
