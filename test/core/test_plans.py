# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Action plans: synthesis drops what did not contribute, eq. 1, eq. 2, the library."""

from artplan_ros.core.plans import (ActionPlan, correct_distance, moves_from_cells, PlanLibrary,
                                    synthesize_plan, total_reward)
from artplan_ros.core.reward import immediate_reward
from artplan_ros.core.types import Direction, Move, MoveOutcome

F, B, L, R = Direction.FORWARD, Direction.BACKWARD, Direction.LEFT, Direction.RIGHT


def test_eq2_distance_correction():
    assert correct_distance(4, 6, delta=1) == 5
    assert correct_distance(4, 2, delta=1) == 3
    assert correct_distance(4, 4, delta=2) == 4
    assert correct_distance(1, 0, delta=3) == 1


def test_eq1_total_reward():
    assert total_reward([3, 2, 1], [1.0, 0.5, -1.0]) == 3 + 1 - 1


def test_immediate_reward_range_and_sign():
    goal = (0, 0)
    free_toward = MoveOutcome(Move(F, 2), 2, False, (1, 3), False)
    detour = MoveOutcome(Move(R, 2), 2, False, (3, 5), False)
    partial = MoveOutcome(Move(F, 2), 1, True, (2, 3), False)
    blocked = MoveOutcome(Move(F, 2), 0, True, (3, 3), False)
    rs = [immediate_reward((3, 3), o, goal) for o in (free_toward, detour, partial, blocked)]
    assert rs[0] > rs[1] > 0 > rs[2] > rs[3] and all(-1 <= r <= 1 for r in rs)


def test_synthesis_drops_loops_and_back_and_forth():
    # visited: up 2, right 2, back left 2 (a dead end), up 2 more: the plan is fm(4)
    free = {(4, 0), (3, 0), (2, 0), (2, 1), (2, 2), (1, 0), (0, 0)}
    plan = synthesize_plan(free, (4, 0), (0, 0))
    assert plan.moves == (Move(F, 4),)
    assert plan.path_length == 4 and plan.total_reward == 4.0


def test_synthesis_uses_only_known_free_cells():
    # the only known way round: right 2, up 3, left 2
    free = {(3, 0), (3, 1), (3, 2), (2, 2), (1, 2), (0, 2), (0, 1), (0, 0)}
    plan = synthesize_plan(free, (3, 0), (0, 0))
    assert [str(m) for m in plan.moves] == ['rm(2)', 'fm(3)', 'lm(2)']
    assert synthesize_plan(free - {(1, 2)}, (3, 0), (0, 0)) is None


def test_forward_first_among_shortest():
    # turns where the robot met an obstacle: forward as far as it can, then sideways
    free = {(r, c) for r in range(4) for c in range(4)}
    plan = synthesize_plan(free, (3, 0), (0, 3))
    assert plan.moves == (Move(F, 3), Move(R, 3))
    wall = free - {(1, 0), (1, 1)}              # an obstacle two cells up: go up to it, round it
    plan = synthesize_plan(wall, (3, 0), (0, 3))
    assert plan.moves == (Move(F, 1), Move(R, 2), Move(F, 2), Move(R, 1))


def test_moves_from_cells_run_length():
    assert moves_from_cells([(2, 2), (1, 2), (0, 2), (0, 1)]) == [Move(F, 2), Move(L, 1)]


def test_library_keeps_the_better_plan_and_round_trips():
    lib = PlanLibrary()
    long = ActionPlan((Move(R, 3), Move(F, 5), Move(L, 3)), 8.0)
    short = ActionPlan((Move(R, 1), Move(F, 5), Move(L, 1)), 6.0)
    assert lib.offer(2, long)
    assert lib.offer(2, short)
    assert not lib.offer(2, long)
    assert lib.get(2).moves == short.moves and lib.get(2).class_id == 2
    assert not lib.offer(-1, short) and lib.get(7) is None
    again = PlanLibrary.from_state(lib.to_state())
    assert again.get(2) == lib.get(2)


def test_a_failed_plan_is_replaced_whatever_the_new_plans_u():
    """
    Check that a failed plan is replaced whatever the new U.

    Keep-if-better by U (eq. 1), except after the stored plan failed on an episode of its
    class: then the plan that did reach the goal takes its place (the failure's punishment).
    """
    from artplan_ros.core.plans import ActionPlan, PlanLibrary
    from artplan_ros.core.types import Direction, Move

    straight = ActionPlan((Move(Direction.FORWARD, 10),), 10.0)
    detour = ActionPlan((Move(Direction.FORWARD, 4), Move(Direction.LEFT, 3),
                         Move(Direction.FORWARD, 6), Move(Direction.RIGHT, 3)), 14.5)
    lib = PlanLibrary()
    assert lib.offer(0, straight)
    assert not lib.offer(0, detour)                       # worse by U: kept out
    assert lib.get(0).moves == straight.moves
    assert lib.offer(0, detour, replace_stored=True)      # the straight plan failed
    assert lib.get(0).moves == detour.moves
