# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Reinforcement that keeps improving a plan (issue 16): tries for a shorter way, eq. 1."""

import random

from artplan_ros.core.experience import Experience
from artplan_ros.core.planner import Planner
from artplan_ros.core.shortest import shortest_path_length
from artplan_ros.core.vision import VisionSensor
from artplan_ros.core.workspace import WorkSpace
from artplan_ros.experiment import core_params
from bench.path_quality import make_layout
import pytest

#: the worlds of these tests were chosen for what the first, searching episode learns (or a
#: plan left for the search does) with the search handing over to the replanning at the
#: 4th stop at one cell (loop_visits 4, before issue 16's earlier hand-over): they test the
#: plan's tries, not the search; and with the search's avoidance rounds drawn by R alone
#: (search_view_side off: the view's shorter side changes which way the first episode goes)
SEARCH = {'loop_visits': 4, 'search_view_side': False}


def _walk(robot, vision, world, scen) -> None:
    """Drive a begun episode of `scen` to its end: sense, decide, move, observe."""
    reading = vision.sense(scen.grid, scen.start)
    while (move := robot.decide(reading)) is not None:
        outcome = world.apply(move)
        robot.observe(outcome)
        reading = vision.sense(scen.grid, outcome.position)


def _world():
    """Return a fixed 30x30 bench world (staggered bars) whose first plans go the long way."""
    rng = random.Random(7 * 1000 + 30)
    layouts = [make_layout(30, rng) for _ in range(3)]
    return layouts[2].scenario('fixed')


def _encounters(n: int, **planner):
    """N encounters of one world with one robot (product defaults); summaries and plans."""
    scen = _world()
    return scen, _repeat(scen, n, 9, **planner)


def test_the_fifth_encounter_is_shorter_than_the_second():
    """
    Check that tries for a shorter way shorten the path over encounters.

    Without them (explore_budget 0) the 5th encounter still goes the long way round.
    """
    scen, tried = _encounters(5)
    _, fixed = _encounters(5, explore_budget=0.0)
    shortest = shortest_path_length(scen.grid, scen.start, scen.goal)
    assert tried[4][0].path_length < tried[1][0].path_length
    assert tried[4][0].path_length == shortest
    assert fixed[4][0].path_length > shortest          # the long way round stays
    assert any(s.explored for s, _, _ in tried[2:])
    for s, _, _ in tried[1:]:          # a try is no search: solved from experience
        assert s.reached_goal and s.used_plan and not s.searched


@pytest.mark.parametrize('budget', [0.1, 0.25])
def test_a_failed_try_costs_at_most_its_budget_and_keeps_the_stored_plan(budget):
    """
    Check that a try that finds no shorter way returns to the best walk within its budget.

    Every episode after the first is at most (1 + explore_budget x (1 + the tries that
    failed before)) x the best walk so far (a failed try: an episode longer than it), and
    the class's stored plan never gets longer (eq. 1 keeps the better one).
    """
    _, eps = _encounters(6, explore_budget=budget)
    best, failed = None, 0
    for summary, _, stored in eps[1:]:
        if best is not None:
            assert summary.path_length <= best + int(budget * (1 + failed) * best)
            failed += summary.path_length > best
        best = summary.path_length if best is None else min(best, summary.path_length)
    lengths = [stored.path_length for _, _, stored in eps]
    assert all(b <= a for a, b in zip(lengths, lengths[1:]))


_DETOUR_WORLD = '\n'.join([
    '......G......',
    '.............',
    '.............',
    '....#####....',
    '.............',
    '.............',
    '.............',
    '.............',
    '......S......',
])


def _follow(plan, world_text=_DETOUR_WORLD, stale=(), **planner):
    """
    Follow a stored plan on a world once; (scenario, summary, cells a shortcut took unsensed).

    `stale`: cells the robot believes sensed free at the start (a reading that is out of
    date: the world changed since).
    """
    from artplan_ros.core.scenarios import scenario_from_text
    from artplan_ros.core.types import Recognition
    p = core_params()
    scen = scenario_from_text('detour', world_text)
    robot = Planner(seed=1, **{**p.get('planner', {}), **planner})
    vision = VisionSensor(**p.get('vision', {}))
    world = WorkSpace(scen)
    robot.begin_episode(scen.start, scen.goal, Recognition(0, 1.0, False, 1), plan)
    robot.known_free |= set(stale)
    reading = vision.sense(scen.grid, scen.start)
    unsensed = []                       # cells a shortcut moved over before they were sensed
    while (move := robot.decide(reading)) is not None:
        before, sensed = robot.pos, set(robot.known_free)
        outcome = world.apply(move)
        dr, dc = move.direction.delta
        if robot.branches[-1] == 'shortcut':
            unsensed += [(before[0] + dr * k, before[1] + dc * k)
                         for k in range(1, outcome.moved + 1)
                         if (before[0] + dr * k, before[1] + dc * k) not in sensed]
        robot.observe(outcome)
        reading = vision.sense(scen.grid, outcome.position)
    summary, _ = robot.finish()
    return scen, summary, unsensed


def _detour_plan():
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Direction, Move
    F, L, R = Direction.FORWARD, Direction.LEFT, Direction.RIGHT
    moves = (Move(L, 3), Move(F, 2), Move(R, 3), Move(F, 1), Move(L, 3), Move(F, 3),
             Move(R, 3), Move(F, 2))
    return ActionPlan(moves, 0.0, 0)


def test_a_needless_detour_the_sensor_shows_is_cut_short():
    """
    Check that the 2nd encounter takes the way its sensing shows instead of the stored detour.

    The stored plan (as a first, searching encounter may leave it) steps three cells left
    and back before the wall although the far sensor loop shows the way ahead free; the
    wall itself still needs its avoidance. With shortcut_reach 0 the plan is followed as
    stored (20 cells); with the shortcut the path is shorter, only over cells sensed free
    before the move, and it is still solved from the plan without a search.
    """
    plan = _detour_plan()
    scen, stored, _ = _follow(plan, shortcut_reach=0)
    assert stored.reached_goal and stored.path_length == plan.path_length == 20
    scen, cut, unsensed = _follow(plan)
    assert cut.reached_goal and cut.used_plan and not cut.searched
    assert cut.path_length < plan.path_length
    assert cut.path_length == shortest_path_length(scen.grid, scen.start, scen.goal)
    assert unsensed == []


def test_a_blocked_shortcut_goes_back_to_the_plan():
    """
    Check that a shortcut the sensor shows blocked costs only its way back.

    The robot believes three cells sensed free beside and ahead (out of date: one is
    blocked now), so it takes a shortcut over them; the sensor shows it blocked after the
    first cell, the robot goes back to where it began and follows the plan on exactly as
    without shortcuts, to the goal without a search or a collision.
    """
    world = _DETOUR_WORLD.splitlines()
    world[7] = world[7][:6] + '##' + world[7][8:]
    plan = _detour_plan()
    _, summary, _ = _follow(plan, '\n'.join(world), stale=[(7, 7), (6, 7), (6, 6)])
    _, as_stored, _ = _follow(plan, '\n'.join(world), shortcut_reach=0)
    assert summary.reached_goal and summary.used_plan and not summary.searched
    assert summary.collisions == 0 and summary.explored
    assert summary.trace[2:] == as_stored.trace
    assert summary.path_length == as_stored.path_length + 2


_POCKET_WORLD = '\n'.join([
    '.......G.......',
    '...............',
    '...............',
    '....#######....',
    '....#.....#....',
    '....#.....#....',
    '....#.....#....',
    '...............',
    '...............',
    '...............',
    '.......S.......',
])


def _pocket_plan():
    """Into the cup, left inside it, back out below its wall, left past it (a search's plan)."""
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Direction, Move
    F, B, L, R = Direction.FORWARD, Direction.BACKWARD, Direction.LEFT, Direction.RIGHT
    return ActionPlan((Move(F, 6), Move(L, 2), Move(B, 3), Move(L, 2), Move(F, 7), Move(R, 4)),
                      0.0, 0)


def _twice(world_text, plan=None, **planner):
    """Follow a plan (the pocket plan) on one world in two episodes of one robot; summaries."""
    from artplan_ros.core.scenarios import scenario_from_text
    from artplan_ros.core.types import Recognition
    p = core_params()
    scen = scenario_from_text('pocket', world_text)
    robot = Planner(seed=1, **{**p.get('planner', {}), **SEARCH, **planner})
    vision = VisionSensor(**p.get('vision', {}))
    out = []
    for _ in range(2):
        world = WorkSpace(scen)
        view = vision.structure_view(scen.grid, scen.start)
        robot.begin_episode(scen.start, scen.goal, Recognition(0, 1.0, False, 1),
                            plan or _pocket_plan(), view=view, view_robot=vision.robot_cell)
        _walk(robot, vision, world, scen)
        out.append(robot.finish()[0])
    return scen, out


def test_a_plan_into_a_pocket_turns_earlier_where_the_robot_met_the_structure():
    """
    Check the earlier turn past a pocket (core.tries, `pocket_turn`).

    The stored plan goes into the cup, left inside it, back out and left past its wall
    (24 cells). On the robot's first episode there it is followed as stored; on the
    second the robot turns where the backward move would have ended and reaches the goal
    by the shortest way (18), from the plan, without a search. With pocket_turn off the
    second episode follows the plan as stored.
    """
    scen, (first, second) = _twice(_POCKET_WORLD)
    _, (_, stored) = _twice(_POCKET_WORLD, pocket_turn=False)
    shortest = shortest_path_length(scen.grid, scen.start, scen.goal)
    assert first.path_length == stored.path_length == 24
    assert second.reached_goal and second.used_plan and not second.searched
    assert second.explored and second.path_length == shortest == 18


def test_an_earlier_turn_the_sensor_shows_blocked_goes_back_to_the_stored_plan():
    """
    Check that an earlier turn the sensor shows blocked costs nothing: the plan goes on.

    A box beside the turn point, on the row below the cup, blocks the earlier turn where it
    starts: the robot follows the stored plan on from there to the goal, as long as
    without the try, with no search and no collision.
    """
    world = _POCKET_WORLD.splitlines()
    world[7] = world[7][:6] + '#' + world[7][7:]
    # back_off 0: backing off the blocked turn (issue 16) would find a shorter way here
    scen, (_, second) = _twice('\n'.join(world), back_off=0)
    _, (_, stored) = _twice('\n'.join(world), pocket_turn=False, back_off=0)
    assert second.reached_goal and second.used_plan and not second.searched
    assert second.collisions == 0 and second.explored
    assert second.path_length == stored.path_length == 24


_TURN_WORLD = '\n'.join([
    '......G......',
    '.............',
    '.............',
    '#########....',
    '......#......',
    '.............',
    '.............',
    '.............',
    '....S........',
])


def test_on_a_structure_met_before_the_plan_turns_where_it_was_learnt():
    """
    Check `turn_as_stored`: no run-on to contact before a turn the sensor shows open.

    The stored plan (the shortest, 16 cells) turns right two rows short of the wall,
    under a box that hangs below it. Run on to the wall first (eq. 2's d + Delta), the
    side move meets the box and the plan is reversed and left for the search; on the
    robot's second episode there, with the side open for the next move, it turns where
    the plan was learnt and follows it to the goal. With turn_as_stored off the second
    episode is longer. (Both with explore_budget 0: with it on, the product's default, the
    second episode follows the plan as learnt where the sensing agrees with the memory, the
    shortest here too.)
    """
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Direction, Move
    F, L, R = Direction.FORWARD, Direction.LEFT, Direction.RIGHT
    plan = ActionPlan((Move(F, 3), Move(R, 5), Move(F, 5), Move(L, 3)), 0.0, 0)
    # back_off 0: backing off from the box (test_a_side_move_blocked_nearer_...) would save
    # the first episode too
    scen, (first, second) = _twice(_TURN_WORLD, plan, explore_budget=0.0, back_off=0)
    _, (_, off) = _twice(_TURN_WORLD, plan, turn_as_stored=False, explore_budget=0.0,
                         back_off=0)
    _, (_, known) = _twice(_TURN_WORLD, plan, turn_as_stored=False, back_off=0)
    shortest = shortest_path_length(scen.grid, scen.start, scen.goal)
    assert first.path_length > shortest == plan.path_length == 16
    assert second.reached_goal and second.used_plan and not second.searched
    assert second.path_length == shortest
    assert off.path_length > shortest
    assert known.path_length == shortest and known.used_plan and not known.searched


def test_a_side_move_blocked_nearer_than_stored_backs_off_to_where_it_is_open():
    """
    Check `back_off`: the forward move ran on to contact, the plan's side move is blocked.

    The plan of the test above run on to the wall (no earlier episode there, so the run-on
    to contact before the turn) ends under the box, where its side move is blocked one
    cell away: the robot backs one row and follows the plan from there, the shortest way
    plus the run-on and back (18), without a search. With back_off 0 the side move is
    reversed and the plan left for the search.
    """
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Direction, Move
    F, L, R, B = Direction.FORWARD, Direction.LEFT, Direction.RIGHT, Direction.BACKWARD
    plan = ActionPlan((Move(F, 3), Move(R, 5), Move(F, 5), Move(L, 3)), 0.0, 0)
    kw = {'explore_budget': 0.0, 'turn_as_stored': False}
    scen, (first, _) = _twice(_TURN_WORLD, plan, **kw)
    _, (without, _) = _twice(_TURN_WORLD, plan, back_off=0, **kw)
    shortest = shortest_path_length(scen.grid, scen.start, scen.goal)
    assert first.reached_goal and first.used_plan and not first.searched
    assert first.path_length == shortest + 2 and first.collisions == 0
    assert Move(B, 1) in first.trace
    assert without.searched and without.plan_failed and without.path_length > first.path_length


_SHIFTED_CUP_WORLD = '\n'.join(
    ['.....G.......', '.............', '..#######....'] + ['..#.....#....'] * 4
    + ['.............', '.....S.......'])


def test_a_side_move_that_ends_below_the_obstacle_runs_on_until_the_way_forward_is_open():
    """
    Check `side_run_on`: a plan learnt on a cup one column further right.

    From below the cup the way forward is open, so the plan's side move (left 3) has
    nothing to open there and runs its stored length, to below the cup's left wall,
    where the plan's forward move is blocked at once. It runs on one cell (d + Delta) and
    the plan goes on to the goal: the shortest way, no search. With side_run_on off the
    blocked forward move is dropped, the next side move leads back under the cup, into
    it, and the plan fails.
    """
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Direction, Move
    F, L, R = Direction.FORWARD, Direction.LEFT, Direction.RIGHT
    plan = ActionPlan((Move(F, 1), Move(L, 3), Move(F, 6), Move(R, 3), Move(F, 1)), 0.0, 0)
    # no view re-targeting, tries, run-on to contact or backing off: the side move alone
    kw = {'retarget': False, 'explore_budget': 0.0, 'shift_tolerance': 0, 'back_off': 0}
    scen, (first, _) = _twice(_SHIFTED_CUP_WORLD, plan, **kw)
    _, (without, _) = _twice(_SHIFTED_CUP_WORLD, plan, side_run_on=False, **kw)
    shortest = shortest_path_length(scen.grid, scen.start, scen.goal)
    assert first.reached_goal and not first.searched and first.plan_failed_at is None
    assert first.path_length == shortest and first.collisions == 0
    assert without.plan_failed and without.path_length > shortest


_LOWER_WALL_WORLD = '\n'.join(['........G......', '...............', '.##############']
                              + ['.#.............'] * 7 + ['...............', '........S......'])


def test_a_side_move_cut_at_contact_backs_off_below_the_wall_and_goes_on():
    """
    Check `side_back_off`: a plan learnt on a cup whose left wall ended two rows higher.

    The plan's side move (left 8, nothing to open: the way ahead is free inside the cup)
    is stopped at contact by the wall after 6 cells, beyond the far loop's reach where it
    began. The robot backs one row, where that side is open, goes on sideways past the wall
    and up outside it (the forward move one cell longer): the shortest way plus the cell
    into the cup and back, no search. With side_back_off 0 the forward move runs up inside
    the cup, its side moves stay blocked, the plan is mirrored and then fails.
    """
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Direction, Move
    F, L, R, B = Direction.FORWARD, Direction.LEFT, Direction.RIGHT, Direction.BACKWARD
    plan = ActionPlan((Move(F, 2), Move(L, 8), Move(F, 9), Move(R, 8)), 0.0, 0)
    kw = {'retarget': False, 'explore_budget': 0.0}
    scen, (first, _) = _twice(_LOWER_WALL_WORLD, plan, **kw)
    _, (without, _) = _twice(_LOWER_WALL_WORLD, plan, side_back_off=0, **kw)
    shortest = shortest_path_length(scen.grid, scen.start, scen.goal)
    assert first.reached_goal and not first.searched and first.plan_failed_at is None
    assert first.path_length == shortest + 2 and first.collisions == 1
    assert Move(B, 1) in first.trace and Move(F, 10) in first.trace
    assert without.plan_failed and without.searched and without.path_length > 3 * shortest


_OFFSET_WORLD = '\n'.join([
    '.....G.........',
    '...............',
    '...............',
    '##########.....',
    '...............',
    '...............',
    '...............',
    '...............',
    '...............',
    '.......S.......',
])


def test_the_view_judges_the_plans_avoidance_not_an_offset_onto_the_goal_column():
    """
    Check `retarget_past_offset`: the view's shorter side is judged at the plan's avoidance.

    The stored plan first steps two cells onto the goal column (five rows short of the
    wall), then avoids the wall on its right, where it ends. Judged at that offset, the
    view's shorter side (right) differs from the offset's (left), so the whole plan is
    mirrored, its avoidance too, and led round the left, where the wall runs to the map's
    edge, until the side counts as blocked and the plan is reversed: twice as long. Judged
    at the avoidance, which already goes right, the plan is followed as stored.
    """
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Direction, Move
    F, L, R = Direction.FORWARD, Direction.LEFT, Direction.RIGHT
    plan = ActionPlan((Move(L, 2), Move(F, 5), Move(R, 5), Move(F, 4), Move(L, 5)), 0.0, 0)
    _, (judged, _) = _twice(_OFFSET_WORLD, plan)
    _, (mirrored, _) = _twice(_OFFSET_WORLD, plan, retarget_past_offset=False)
    assert judged.reached_goal and judged.used_plan and not judged.searched
    assert judged.path_length <= plan.path_length == 21
    assert not judged.reversed
    assert mirrored.reversed and mirrored.path_length > 2 * plan.path_length


def _bench_world(seed: int, n: int, index: int):
    """Return world `index` of bench.path_quality's worlds for a seed and size."""
    rng = random.Random(seed * 1000 + n)
    return [make_layout(n, rng) for _ in range(index + 1)][index].scenario('bench')


def _repeat(scen, n: int, seed: int, **planner):
    """
    Run n encounters of one world with one robot and one memory (product defaults).

    Returns (summary, recalled plan, the class's stored plan after the commit) per encounter.
    """
    robot, experience, vision = _robot(seed, **planner)
    out = []
    for _ in range(n):
        rec, plan, summary, new = _attempt(robot, experience, vision, scen)
        _commit(experience, rec, summary, new)
        out.append((summary, plan, experience.library.get(rec.class_id)))
    return out


def _robot(seed: int, **planner):
    """Return a robot with the product defaults but SEARCH: (planner, experience, sensor)."""
    p = core_params()
    return (Planner(seed=seed, **{**p.get('planner', {}), **SEARCH, **planner}),
            Experience(**p.get('recognizer', {})), VisionSensor(**p.get('vision', {})))


def _attempt(robot, experience, vision, scen):
    """Run one episode of `scen` up to its commit: (recognition, recalled plan, summary, plan)."""
    world = WorkSpace(scen)
    view = vision.structure_view(scen.grid, scen.start)
    rec, plan = experience.recall(view)
    robot.begin_episode(scen.start, scen.goal, rec, plan, view=view,
                        view_robot=vision.robot_cell)
    _walk(robot, vision, world, scen)
    summary, new = robot.finish()
    return rec, plan, summary, new


def _commit(experience, rec, summary, new) -> None:
    """Commit an episode of _attempt to the experience (eq. 1 decides what is stored)."""
    experience.commit(rec.class_id, new, summary.path_length, summary.reached_goal,
                      summary.plan_failed_at is not None)


def test_the_second_encounter_of_a_60x60_world_follows_the_plan_as_learnt():
    """
    Check the known way from the 2nd encounter on: within 15 % of the shortest on 60x60.

    A 60x60 bench world (development seed 203, a wall): the first, searching episode
    leaves a plan that eq. 2 follows round the long way (1.26x the shortest, explore_budget
    0); followed as learnt while the sensing agrees with what the robot sensed there (its
    memory of the structure, never the map) the 2nd encounter is within 1.15x, solved from
    experience (no search). view_cells off: with the structure view's cells the plan is
    the shortest way already (test_the_structure_view_shows_the_short_side_...).
    """
    scen = _bench_world(203, 60, 0)
    shortest = shortest_path_length(scen.grid, scen.start, scen.goal)
    (first, _, _), (second, _, _) = _repeat(scen, 2, 203, view_cells=False)
    _, (as_plan, _, _) = _repeat(scen, 2, 203, explore_budget=0.0, view_cells=False)
    assert first.searched and first.reached_goal
    assert second.reached_goal and second.used_plan and not second.searched
    assert second.path_length <= 1.15 * shortest
    assert as_plan.path_length > 1.15 * shortest


def test_the_second_encounter_takes_a_shortcut_over_cells_sensed_there_before():
    """
    Check that a plan followed as learnt takes a shortcut over cells the robot sensed free.

    A 30x30 bench world (development seed 41, staggered bars): the plan is the shortest
    over what the first, searching episode sensed, and on the 2nd encounter the far sensor
    loop shows cells that, with those the first episode sensed free there (the robot's own
    memory, never the map), give a way two cells shorter: it takes it (explored, no
    search) and reaches the goal on a shortest path; with shortcut_reach 0 it follows the
    plan as learnt, two cells longer. view_cells off: with the structure view's cells the
    plan synthesised from the first episode is the shortest way already.
    """
    scen = _bench_world(41, 30, 0)
    shortest = shortest_path_length(scen.grid, scen.start, scen.goal)
    (first, _, _), (second, _, _) = _repeat(scen, 2, 41, loop_visits=2, view_cells=False)
    _, (as_learnt, _, _) = _repeat(scen, 2, 41, loop_visits=2, shortcut_reach=0,
                                   view_cells=False)
    assert first.searched and first.reached_goal
    assert second.reached_goal and second.used_plan and not second.searched
    assert second.explored and second.path_length == shortest
    assert not as_learnt.explored and as_learnt.path_length == shortest + 2


@pytest.mark.parametrize('refused', [1, 2, 3])
def test_an_episode_run_again_after_a_refused_commit_leaves_no_trace(refused):
    """
    Check that an attempt whose commit was refused does not change the later episodes.

    The graph's planner runs an episode again when the recognizer refuses its commit (a
    stale ticket after a restart), from the random state and the structure memory of its
    start. Six encounters of one world with encounter `refused` attempted twice give the
    same episodes, the same stored plan and the same memory as six plain encounters; with
    only the random state put back, the refused attempt's memory makes later encounters
    differ (checked below, so the test sees the memory matter). view_cells off: the
    structure view's cells make the memory matter less on this world (at encounter 3 not).
    """
    scen = _world()
    plain = _repeat(scen, 6, 9, view_cells=False)

    def run(restore_memory: bool):
        robot, experience, vision = _robot(9, view_cells=False)
        out = []
        for i in range(6):
            if i == refused:
                rng, memory = robot.rng.getstate(), robot.memory_snapshot()
                _attempt(robot, experience, vision, scen)           # commit refused
                robot.rng.setstate(rng)
                if restore_memory:
                    robot.restore_memory(memory)
            rec, _, summary, new = _attempt(robot, experience, vision, scen)
            _commit(experience, rec, summary, new)
            out.append((summary, experience.library.get(rec.class_id)))
        return out

    again = run(True)
    assert [s for s, _ in again] == [s for s, _, _ in plain]
    assert again[-1][1] == plain[-1][2]
    without = run(False)
    assert [s for s, _ in without] != [s for s, _, _ in plain]


def _cup(inside: int) -> str:
    """Return a 17-column world with a cup `inside` cells wide (both sides closed) above S."""
    left = (17 - inside - 2) // 2
    row = '.' * left + '#{}#' + '.' * (17 - left - inside - 2)
    return '\n'.join(['........G........', '.' * 17, '.' * 17,
                      row.format('#' * inside)] + [row.format('.' * inside)] * 4
                     + ['.' * 17] * 3 + ['........S........'])


def test_a_plan_that_fails_in_a_cup_hands_over_to_the_replanning():
    """
    Check that a recalled plan failing deep in a look-alike structure replans, not searches.

    The stored plan (learnt where the obstacle's left end was open) goes up into a cup and
    avoids on the left; here the cup is closed on both sides, so the side stays blocked
    and the plan fails inside the cup. The goal-directed replanning over what the robot
    sensed (replan_after_failure) leads out of it shorter than the paper's search (default);
    both reach the goal and count as searched (a failed plan is no solution from
    experience). The mirrored plan (the paper's opposite direction) is tried first on
    both sides (`pocket_replan` 0: with it the cup's far wall, sensed, skips the mirror).
    """
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Direction, Move
    F, L, R = Direction.FORWARD, Direction.LEFT, Direction.RIGHT
    plan = ActionPlan((Move(F, 6), Move(L, 3), Move(F, 4), Move(R, 3), Move(F, 2)), 0.0, 0)
    scen, replanned, _ = _follow(plan, _cup(9), replan_after_failure=True, pocket_replan=0)
    _, searched, _ = _follow(plan, _cup(9), pocket_replan=0)   # the paper's search
    for s in (replanned, searched):
        assert s.reached_goal and s.plan_failed_at == 1 and s.searched and s.reversed
        assert s.fallback_reason == 'the side the plan avoids on stays blocked'
    assert replanned.replanned
    assert replanned.path_length < searched.path_length
    assert replanned.path_length < 2.5 * shortest_path_length(scen.grid, scen.start, scen.goal)


def test_a_side_move_shut_at_contact_in_a_pocket_replans_without_the_mirror():
    """
    Check `pocket_replan`: a side move stopped at contact in a pocket replans at once.

    The stored plan goes up into a cup and avoids on the left; here the cup is closed on
    both sides. In a cup 7 cells wide the robot's far loop sensed the right wall from where
    the side move began, so the mirror (the paper's opposite direction) would only lead
    into it: with `pocket_replan` (default) the plan fails at the left wall and the
    replanning leads out, no mirror; with 0 the mirror and then the search follow, longer.
    In a cup 11 cells wide, looked at over 4 cells only, the right wall lies beyond: the
    mirror is tried as with 0.
    """
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Direction, Move
    F, L, R = Direction.FORWARD, Direction.LEFT, Direction.RIGHT
    plan = ActionPlan((Move(F, 6), Move(L, 3), Move(F, 4), Move(R, 3), Move(F, 2)), 0.0, 0)
    scen, pocket, _ = _follow(plan, _cup(7))
    _, mirrored, _ = _follow(plan, _cup(7), pocket_replan=0)
    assert pocket.reached_goal and pocket.plan_failed_at == 1 and pocket.replanned
    assert not pocket.reversed and pocket.searched
    assert pocket.fallback_reason == 'the side the plan avoids on is shut at contact'
    assert mirrored.reached_goal and mirrored.reversed
    assert pocket.path_length < mirrored.path_length
    assert pocket.path_length < 2 * shortest_path_length(scen.grid, scen.start, scen.goal)
    _, wide, _ = _follow(plan, _cup(11), pocket_replan=4)
    _, wide_off, _ = _follow(plan, _cup(11), pocket_replan=0)
    assert wide.reversed and wide.path_length == wide_off.path_length


def test_the_structure_view_shows_the_short_side_the_first_episode_never_walked():
    """
    Check `view_cells`: the structure view's cells count as sensed for the plan.

    On this 30x30 offset wall the first, searching episode goes round the long side, so
    the plan synthesised from the cells its far loop sensed is 41 cells; the structure
    view it saw from the start shows the way past the wall's near end free, so with the
    view's cells the plan, followed on the 2nd encounter, is the shortest way. The first
    episode itself is the same with and without them (the view only joins the plan and
    the memory at the end).
    """
    scen = _bench_world(61, 30, 0)
    shortest = shortest_path_length(scen.grid, scen.start, scen.goal)
    runs = {}
    for on in (True, False):
        robot = Planner(seed=61, **{**core_params().get('planner', {}), 'view_cells': on})
        experience = Experience(**core_params().get('recognizer', {}))
        vision = VisionSensor(**core_params().get('vision', {}))
        runs[on] = []
        for _ in range(2):
            rec, _, summary, new = _attempt(robot, experience, vision, scen)
            _commit(experience, rec, summary, new)
            runs[on].append(summary)
    (first, second), (first_off, second_off) = runs[True], runs[False]
    assert first.trace == first_off.trace and first.searched
    assert second.reached_goal and second.used_plan and not second.searched
    assert second.path_length == shortest < second_off.path_length


def test_view_cells_off_the_map_are_not_taken_as_sensed():
    """
    Check that a view cell off the map (which reads free) never counts as sensed free.

    The robot starts one column from the map's left edge, five rows below the goal row:
    only the rows from the goal's to the start's and the columns the far loop showed free
    at the start (one to the left, where the edge is sensed blocked) are taken.
    """
    import numpy as np
    from artplan_ros.core.planner import _view_cells
    view = np.zeros((20, 7), dtype=np.uint8)
    view[15, 5] = 1
    free, blocked = _view_cells(view, (17, 3), (5, 1), (0, 1), (1, 4))
    assert free | blocked == {(r, c) for r in range(5) for c in range(5)}
    assert blocked == {(3, 3)}


#: a wall 9 rows ahead of the start, from one column left of the start to the map's right
#: edge: the structure view (3 columns each side) shows its left end, the far loop (4 cells)
#: does not reach it from the start
_WALL_AHEAD = '\n'.join(['.....G.......', '.............', '.............',
                         '....#########', *['.............'] * 8, '.....S.......'])
#: the same wall with a cup hanging from it round the start's column (its walls down to 4
#: rows above the start): the shortest way turns left at once, past the cup's left wall
_CUP_AHEAD = '\n'.join(['.....G.......', '.............', '.............',
                        '....#########', *['....#...#....'] * 5, *['.............'] * 3,
                        '.....S.......'])


def _no_plan_episode(world_text, experienced: bool, seed: int = 3, **planner):
    """
    Run an episode with no plan (a new class) on a world; (scenario, summary, branches).

    `experienced`: the robot solved the same world once before (under another class, so
    its memory of structures is not empty); else it is tabula rasa.
    """
    from artplan_ros.core.scenarios import scenario_from_text
    from artplan_ros.core.types import Recognition
    p = core_params()
    scen = scenario_from_text('no plan', world_text)
    robot = Planner(seed=seed, **{**p.get('planner', {}), **planner})
    vision = VisionSensor(**p.get('vision', {}))
    view = vision.structure_view(scen.grid, scen.start)
    for cls in ((0, 1) if experienced else (1,)):
        world = WorkSpace(scen)
        robot.begin_episode(scen.start, scen.goal, Recognition(cls, 1.0, True, cls + 1), None,
                            view=view, view_robot=vision.robot_cell)
        _walk(robot, vision, world, scen)
        summary, _ = robot.finish()
    return scen, summary, list(robot.branches)


def test_a_new_class_on_an_experienced_robot_goes_by_the_replanning():
    """
    Check `new_class_replan`: no plan on a robot with experience, no paper's search.

    The robot has solved a structure before (its memory is not empty): an episode with no
    plan goes by the goal-directed replanning over its own sensing from its first move (no
    avoidance round, no random draw), counted as searched with the new class as the reason,
    and past this cup it is the shortest way. A tabula-rasa robot, and the experienced one
    with the parameter off, search (steps 0-3) and go further.
    """
    scen, replanned, branches = _no_plan_episode(_CUP_AHEAD, True)
    _, tabula_rasa, rasa_branches = _no_plan_episode(_CUP_AHEAD, False)
    _, off, off_branches = _no_plan_episode(_CUP_AHEAD, True, new_class_replan=False)
    shortest = shortest_path_length(scen.grid, scen.start, scen.goal)
    assert set(branches) == {'replan'} and replanned.replanned and replanned.searched
    assert replanned.fallback_reason == 'a new class: no plan yet'
    assert replanned.reached_goal and replanned.path_length == shortest
    for summary, b in ((tabula_rasa, rasa_branches), (off, off_branches)):
        assert summary.reached_goal and summary.searched and 'avoid' in b
        assert summary.path_length > shortest


def test_the_replanning_knows_the_obstacles_its_structure_view_showed():
    """
    Check `replan_view`: the view's obstacles ahead count as sensed for the replanning.

    From the start the structure view shows the cup ahead and its left wall's outside free,
    beyond the far loop: the replanning of a new class turns left at once, on the shortest
    way. With replan_view off it only knows what the far loop sensed, goes forward first,
    into the cup, and round it later, a longer way.
    """
    from artplan_ros.core.types import Direction
    scen, seen, _ = _no_plan_episode(_CUP_AHEAD, True)
    _, unseen, _ = _no_plan_episode(_CUP_AHEAD, True, replan_view=False)
    shortest = shortest_path_length(scen.grid, scen.start, scen.goal)
    assert seen.trace[0].direction == Direction.LEFT and seen.path_length == shortest
    assert unseen.trace[0].direction == Direction.FORWARD
    assert unseen.replanned and unseen.path_length > shortest


def test_the_search_starts_toward_the_side_the_view_shows_shorter():
    """
    Check `search_view_side`: the first avoidance round goes where the obstacle ends sooner.

    A tabula-rasa robot (the paper's search) at the wall: the structure view shows the
    wall's left end one column past the start's, its right end out of view. With the
    parameter every seed's first avoidance move goes left; with R alone (off) some go right.
    """
    from artplan_ros.core.types import Direction
    first = {}
    for on in (True, False):
        first[on] = set()
        for seed in range(12):
            _, summary, branches = _no_plan_episode(_WALL_AHEAD, False, seed=seed,
                                                    search_view_side=on)
            assert summary.reached_goal
            first[on].add(summary.trace[branches.index('avoid')].direction)
    assert first[True] == {Direction.LEFT}
    assert first[False] == {Direction.LEFT, Direction.RIGHT}


def test_a_plan_that_fails_on_a_shifted_cup_replans_over_the_obstacles_it_recalls():
    """
    Check `replan_memory`: a failed plan replans over the class's recalled obstacles.

    bench.path_quality's 60x60 world 0 of seed 71, shifted (every obstacle 1-2 cells off):
    the plan learnt on the first encounter leads into the shifted cup, whose side stays
    blocked. The robot sensed the cup on its first encounter (same class); matched on the
    cells it senses inside the cup now, those obstacles are recalled where they lie here and
    the replanning goes out and round the outside (101 cells), where with 0 it feels its way
    along the inside after the mirror (141). The first encounters are the same.
    """
    from bench.path_quality import family
    n, seed = 60, 71
    rng = random.Random(seed * 1000 + n)
    lay = make_layout(n, rng)
    worlds = family(lay, 'shifted', 2, random.Random(seed + n))
    runs = {}
    for memory in (4, 0):
        p = core_params()
        robot = Planner(seed=seed, **{**p.get('planner', {}), 'replan_memory': memory})
        experience = Experience(**p.get('recognizer', {}))
        vision = VisionSensor(**p.get('vision', {}))
        runs[memory] = []
        for scen in worlds:
            rec, plan, summary, new = _attempt(robot, experience, vision, scen)
            _commit(experience, rec, summary, new)
            runs[memory].append((summary, plan))
    (first, _), (second, plan) = runs[4]
    (first_off, _), (second_off, _) = runs[0]
    assert first.trace == first_off.trace
    assert plan is not None and second.plan_failed and second.replanned and second.reached_goal
    assert second.fallback_reason == ('the side the plan avoids on stays blocked where its '
                                      'obstacles are recalled')
    assert second_off.reached_goal and second_off.reversed
    assert second.path_length < second_off.path_length


def test_recalled_obstacles_match_where_sensed_and_never_on_a_cell_sensed_free():
    """
    Check the recall of `replan_memory`: the class's obstacles moved to match those sensed.

    The robot remembers a cup (relative to its start) from an earlier episode of class 0;
    here it has sensed three cells of its top two columns to the right and one of its
    walls: the cup is recalled there, connected to what it matched (a box apart from it is
    not). With fewer matching cells than `replan_memory`, or a recalled cell sensed free,
    nothing is recalled.
    """
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Direction, Move, Recognition
    cup = {(-6, c) for c in range(-2, 3)} | {(r, -2) for r in range(-5, -2)} | {
        (r, 2) for r in range(-5, -2)}
    box = {(-12, 8), (-12, 9)}
    shape = frozenset(cup | box)

    def recall(sensed, free=(), least=4):
        robot = Planner(seed=1, replan_memory=least)
        robot.shapes = {0: (shape,)}
        plan = ActionPlan((Move(Direction.FORWARD, 9),), 0.0, 0)
        robot.begin_episode((20, 10), (5, 10), Recognition(0, 1.0, False, 1), plan)
        robot.known_blocked.update(sensed)
        robot.known_free.update(free)
        return robot._recall_obstacles()

    moved = {(20 + r, 12 + c) for r, c in cup}
    sensed = [(14, 11), (14, 12), (14, 13), (15, 14), (16, 14)]
    assert recall(sensed) == frozenset(moved - set(sensed))
    assert recall(sensed, least=6) == frozenset()
    assert recall(sensed, free=[(15, 10)]) == frozenset()
