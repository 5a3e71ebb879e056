# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Immediate reward r(s, a) in [-1, 1] (paper, sec. 3.1).

Positive when the action leads to a state that avoids the obstacle and lets the
robot approach the goal, negative when the new state limits the movement.
"""

from __future__ import annotations

from .types import MoveOutcome

APPROACH = 1.0     # free move that brings the robot nearer the goal
AVOID = 0.5        # free move that does not approach: it avoids the obstacle (a detour)
LIMITED = -0.5     # move stopped at contact after moving part of the way
BLOCKED = -1.0     # move fully limited: the robot did not move


def manhattan(a: tuple[int, int], b: tuple[int, int]) -> int:
    return abs(a[0] - b[0]) + abs(a[1] - b[1])


def immediate_reward(
    before: tuple[int, int], outcome: MoveOutcome, goal: tuple[int, int]
) -> float:
    """r(s, a) for the move that took the robot from `before` to outcome.position."""
    if outcome.collision:
        return BLOCKED if outcome.moved == 0 else LIMITED
    (r, c), (gr, gc) = outcome.position, goal        # manhattan, inlined: once every step
    if (outcome.reached_goal
            or abs(r - gr) + abs(c - gc) < abs(before[0] - gr) + abs(before[1] - gc)):
        return APPROACH
    return AVOID
