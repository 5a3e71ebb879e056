# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The solution searching strategy, steps 0-3 of the paper (sec. 3.1).

0. goal reached -> done, else 1.
1. obstacle B not on the programmed/experienced path P -> follow_P, else 2.
2. B in front and not in left and not in right -> 3 (avoid);
   B not in front and (in left or in right) -> moveForward(step).
   (B in front and in left or right, which the listing leaves open, also goes to 3:
   the blocked side ends its cycle at once, which leads to larger steps and backward.)
3. Avoiding procedure: R in [0, 99], R > 49 right else left; small steps while the
   cycle counter < 4, then the 4-step reversal to the other side; when both cycles
   are spent (both counters 5) they reset and the search continues with larger
   steps, and when those are spent too, with a backward move.

The strategy draws random numbers only from the generator it is handed.
"""

from __future__ import annotations

from dataclasses import dataclass
import random

from .types import Direction, Move, MoveOutcome, quick_init

L, R, F, B = Direction.LEFT, Direction.RIGHT, Direction.FORWARD, Direction.BACKWARD


@quick_init
@dataclass(frozen=True)
class Situation:
    """What the strategy sees at one time step: step 0 and 1 inputs plus the sensor flags."""

    at_goal: bool
    path_move: Move | None      # next move of P (None: P has nothing to do)
    path_blocked: bool          # obstacle B on P
    front: bool
    left: bool
    right: bool
    back: bool
    free_front: int
    free_left: int
    free_right: int
    free_back: int
    forward_limit: int = 1 << 30   # rows left to the goal row (forward moves stop there)

    def free(self, d: Direction) -> int:
        return (self.free_front, self.free_back, self.free_left, self.free_right)[d]


@quick_init
@dataclass(frozen=True)
class Decision:
    move: Move | None
    branch: str     # goal | follow_P | forward | avoid | reverse | larger | backward | stuck


class SearchStrategy:
    """
    The paper's search, steps 0-3.

    Parameters: small_step 1..8 and large_step small_step..16 cells;
    redraw_each_step (literal reading: R is drawn every time step 3 runs, overriding
    the move flags; default False: R is drawn when an avoidance round starts);
    literal_reversal (reverse by 4 * step, default False: by the distance actually
    travelled in the cycle, i.e. back to where the round started).
    """

    def __init__(self, small_step: int = 2, large_step: int = 4,
                 redraw_each_step: bool = False, literal_reversal: bool = False):
        if not 1 <= small_step <= large_step:
            raise ValueError('need 1 <= small_step <= large_step')
        self.small_step = int(small_step)
        self.large_step = int(large_step)
        self.redraw_each_step = bool(redraw_each_step)
        self.literal_reversal = bool(literal_reversal)
        self.reset()

    def reset(self) -> None:
        """Forget the current avoidance (the obstacle has been avoided)."""
        self.active = False
        self.right_move = self.left_move = False
        self.right_cycle = self.left_cycle = 0
        self.step_size = self.small_step
        self.travelled = {L: 0, R: 0}
        self.reversing = False
        self.last_r: int | None = None

    # --- steps 0-2 -------------------------------------------------------------
    def step(self, s: Situation, rng: random.Random, prefer: Direction | None = None) -> Decision:
        """Run steps 0-3 once; `prefer`: the side a new avoidance round starts toward."""
        if s.at_goal:                                              # step 0
            return Decision(None, 'goal')
        if s.path_move is not None and not s.path_blocked:         # step 1
            self.reset()
            return Decision(s.path_move, 'follow_P')
        if not s.front and (s.left or s.right) and s.free_front > 0:  # step 2, second branch
            self.reset()
            limit = s.forward_limit if s.forward_limit > 0 else self.small_step
            return Decision(Move(F, min(s.free_front, self.large_step, limit)), 'forward')
        return self.avoid(s, rng, prefer=prefer)                   # step 2, first branch -> 3

    # --- step 3 ----------------------------------------------------------------
    def _draw(self, rng: random.Random) -> None:
        self.last_r = rng.randint(0, 99)                           # R in [0, 99]
        self.right_move = self.last_r > 49
        self.left_move = not self.right_move

    def avoid(self, s: Situation, rng: random.Random, _depth: int = 0,
              prefer: Direction | None = None) -> Decision:
        """Step 3, the avoiding procedure."""
        if not self.active or self.redraw_each_step:
            start = not self.active
            if start:
                self.active = True
                self.right_cycle = self.left_cycle = 0
                self.travelled = {L: 0, R: 0}
            self._draw(rng)
            if start and prefer is not None:
                self._set_move(prefer)
        if _depth > 8:
            return Decision(None, 'stuck')
        if self.right_cycle < 5 or self.left_cycle < 5:
            if self.right_move:
                return self._side(s, rng, R, _depth)
            return self._side(s, rng, L, _depth)
        # both cycles spent: reset the counters, larger steps, then backward
        self.right_cycle = self.left_cycle = 0
        self.travelled = {L: 0, R: 0}
        if self.step_size < self.large_step:
            self.step_size = self.large_step
            self._draw(rng)
            d = self.avoid(s, rng, _depth + 1)
            return Decision(d.move, 'larger' if d.branch == 'avoid' else d.branch)
        self._draw(rng)
        if s.free_back > 0:
            return Decision(Move(B, min(self.large_step, s.free_back)), 'backward')
        return self.avoid(s, rng, _depth + 1)

    def _side(self, s: Situation, rng: random.Random, side: Direction, depth: int) -> Decision:
        other = L if side == R else R
        cycle = self.right_cycle if side == R else self.left_cycle
        if cycle >= 5:               # this side is spent: only the other one remains
            self._set_move(other)
            return self.avoid(s, rng, depth + 1)
        free = s.free(side)
        if cycle < 4 and free > 0:
            self._bump(side)
            return Decision(Move(side, min(self.step_size, free)), 'avoid')
        # the 4-step reversal (also at once when this side is blocked)
        self._set_move(other)
        if side == R:
            self.right_cycle = 5
        else:
            self.left_cycle = 5
        back = 4 * self.step_size if self.literal_reversal else self.travelled[side]
        self.travelled[side] = 0
        if back > 0 and s.free(other) > 0:
            self.reversing = True
            return Decision(Move(other, back), 'reverse')
        return self.avoid(s, rng, depth + 1)

    def _set_move(self, d: Direction) -> None:
        self.right_move, self.left_move = d == R, d == L

    def _bump(self, side: Direction) -> None:
        if side == R:
            self.right_cycle += 1
        else:
            self.left_cycle += 1

    def observe(self, outcome: MoveOutcome) -> None:
        """Track how far each avoidance side has really gone (for the reversal)."""
        d = outcome.move.direction
        if self.reversing:                      # the reversal brought the robot back
            self.reversing = False
        elif self.active and d in (L, R):
            self.travelled[d] += outcome.moved
