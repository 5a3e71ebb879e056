# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The planner: tabula rasa episodes on random solvable maps, seeds, plans and eq. 2."""

from artplan_ros.core.planner import PARAMETERS, Planner
from artplan_ros.core.scenarios import Scenario, scenario_from_text
from artplan_ros.core.shortest import shortest_path_length
from artplan_ros.core.types import Direction, Recognition
from artplan_ros.core.vision import VisionSensor
from artplan_ros.core.workspace import WorkSpace
from hypothesis import assume, given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest

REC = Recognition(class_id=0, choice=1.0, new_class=True, n_classes=1)
F, B, L, R = Direction.FORWARD, Direction.BACKWARD, Direction.LEFT, Direction.RIGHT

WALL = """\
.........G..........
....................
....................
....................
....................
....................
....................
....................
....................
....................
.....#########......
....................
....................
....................
....................
....................
....................
....................
.........S..........
...................."""


def episode(scen: Scenario, planner: Planner, plan=None, vision=None, with_view=False):
    """Run the lock-step loop, checking every outcome against the map."""
    vision = vision or VisionSensor()
    world = WorkSpace(scen)
    view = vision.structure_view(scen.grid, scen.start) if with_view else None
    planner.begin_episode(scen.start, scen.goal, REC, plan,
                          view=view, view_robot=vision.robot_cell)
    reading = vision.sense(scen.grid, scen.start)
    while (move := planner.decide(reading)) is not None:
        out = world.apply(move)
        assert not scen.grid[out.position], 'entered an obstacle'
        planner.observe(out)
        reading = vision.sense(scen.grid, out.position)
    summary, new_plan = planner.finish()
    assert summary.path_length == world.path_length and summary.collisions == world.collisions
    assert summary.reached_goal == (world.position == scen.goal)
    return summary, new_plan


@st.composite
def solvable_maps(draw):
    n, m = draw(st.integers(5, 16)), draw(st.integers(5, 16))
    cells = draw(st.lists(st.booleans(), min_size=n * m, max_size=n * m))
    density = draw(st.floats(0.0, 0.35))
    keep = np.array(draw(st.lists(st.floats(0, 1), min_size=n * m, max_size=n * m))) < density
    grid = (np.array(cells) & keep).reshape(n, m)
    start = (draw(st.integers(n // 2, n - 1)), draw(st.integers(0, m - 1)))
    goal = (draw(st.integers(0, n // 2 - 1)), draw(st.integers(0, m - 1)))
    grid[start] = grid[goal] = False
    assume(shortest_path_length(grid, start, goal) > 0)
    return Scenario('h', grid, start, goal)


SETTINGS = {
    'max_examples': 60,
    'deadline': None,
    'suppress_health_check': [HealthCheck.too_slow, HealthCheck.filter_too_much],
}


@given(solvable_maps(), st.integers(0, 2**31))
@settings(**SETTINGS)
def test_random_maps_never_enter_obstacles_and_reach_goal(scen, seed):
    summary, plan = episode(scen, Planner(seed=seed))
    assert summary.reached_goal and summary.stop_reason == 'goal'
    assert plan is not None and plan.path_length >= shortest_path_length(
        scen.grid, scen.start, scen.goal)


@given(solvable_maps(), st.integers(0, 2**31), st.integers(1, 12))
@settings(**SETTINGS)
def test_every_episode_ends_within_the_budget_with_a_reason(scen, seed, budget):
    summary, plan = episode(scen, Planner(seed=seed, move_budget=budget))
    assert summary.moves <= budget
    if summary.reached_goal:
        assert summary.stop_reason == 'goal'
    else:
        assert summary.stop_reason == 'budget' and summary.moves == budget and plan is None


@given(solvable_maps(), st.integers(0, 2**31))
@settings(**SETTINGS)
def test_seed_reproduces_the_run_move_for_move(scen, seed):
    a, _ = episode(scen, Planner(seed=seed))
    b, _ = episode(scen, Planner(seed=seed))
    assert a.trace == b.trace and a.path_length == b.path_length


def test_seed_matters_and_clock_seed_by_default():
    scen = scenario_from_text('wall', WALL)
    traces = {tuple(episode(scen, Planner(seed=s))[0].trace) for s in range(12)}
    assert len(traces) > 1                      # the random initial direction
    assert Planner().seed != Planner().seed     # seeded from the clock


def test_generator_is_per_planner_not_per_episode():
    scen = scenario_from_text('wall', WALL)
    p = Planner(seed=5)
    runs = [tuple(episode(scen, p)[0].trace) for _ in range(8)]
    assert len(set(runs)) > 1                   # the draws continue across episodes


def test_returns_to_programmed_path_only_when_obstacle_is_behind():
    scen = scenario_from_text('wall', WALL)    # wall in row 10
    for seed in range(10):
        p = Planner(seed=seed)
        s, _ = episode(scen, p)
        assert s.reached_goal and s.searched
        pos = scen.start
        for move, why in zip(s.trace, p.branches):
            if why == 'follow_P' and move.direction in (L, R) and pos != scen.start:
                assert pos[0] < 10, (seed, pos, move)
            dr, dc = move.direction.delta
            w = WorkSpace(scen)
            w.position = pos
            pos = w.apply(move).position


def test_stored_plan_on_same_structure_fewer_moves_no_collisions():
    scen = scenario_from_text('wall', WALL)
    p = Planner(seed=3)
    first, plan = episode(scen, p)
    second, plan2 = episode(scen, p, plan=plan)
    assert second.used_plan and not second.searched
    assert second.moves < first.moves and second.collisions <= first.collisions
    assert second.path_length <= first.path_length
    assert second.path_length <= 1.15 * shortest_path_length(scen.grid, scen.start, scen.goal)
    assert plan2.path_length <= plan.path_length


def _shift(text, dr, dc):
    s = scenario_from_text('x', text)
    g = np.roll(s.grid, (dr, dc), axis=(0, 1))
    g[s.start] = g[s.goal] = False
    return Scenario('shifted', g, s.start, s.goal)


@pytest.mark.parametrize('shift', [(0, 1), (0, -1), (1, 0), (-1, 0), (0, 2), (0, -2)])
def test_plan_on_shifted_structure_is_corrected_by_eq2(shift):
    base = scenario_from_text('wall', WALL)
    moved = _shift(WALL, *shift)
    bfs = shortest_path_length(moved.grid, moved.start, moved.goal)
    for seed in range(6):
        p = Planner(seed=seed)
        _, plan = episode(base, p)
        s, _ = episode(moved, p, plan=plan)
        assert s.reached_goal and s.used_plan
        assert s.path_length <= 1.5 * bfs


def test_eq2_lengthens_a_lateral_move_that_is_too_short():
    # plan: right 2, up, left 2 -- but the wall is one cell wider on the right
    wider = '..G....\n.......\n.####..\n.......\n..S....'
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Move
    plan = ActionPlan((Move(R, 2), Move(F, 4), Move(L, 2)), 8.0)
    s, new = episode(scenario_from_text('w', wider), Planner(seed=1), plan=plan)
    assert s.reached_goal and s.corrections >= 1 and not s.plan_failed and not s.searched
    assert s.path_length == 3 + 4 + 3          # round the right end, one cell further out


def test_blocked_plan_falls_back_to_search():
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Move
    scen = scenario_from_text('wall', WALL)
    plan = ActionPlan((Move(F, 17),), 17.0)      # straight through the wall
    s, new = episode(scen, Planner(seed=2, max_corrections=0), plan=plan)
    assert s.plan_failed and s.searched and s.reached_goal and new is not None


def test_parameters_validated_and_documented():
    with pytest.raises(TypeError):
        Planner(seed=1, no_such=3)
    with pytest.raises(ValueError):
        Planner(seed=1, small_step=0)
    for name, (default, lo, hi, doc) in PARAMETERS.items():
        assert doc and (lo is None or lo <= default <= hi)


def test_mirrored_structure_reverses_the_plan_once_instead_of_searching():
    # learned round the right end; the mirror image has its gap on the left
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Move
    right_gap = '...G...\n.......\n#####..\n.......\n...S...'
    left_gap = '...G...\n.......\n..#####\n.......\n...S...'
    p = Planner(seed=4)
    s0, plan = episode(scenario_from_text('r', right_gap), p,
                       plan=ActionPlan((Move(F, 1), Move(R, 2), Move(F, 3), Move(L, 2)), 8.0))
    assert s0.reached_goal and not s0.reversed and s0.path_length == 8
    s, _ = episode(scenario_from_text('l', left_gap), p, plan=plan)
    assert s.reached_goal and s.used_plan and s.reversed
    assert not s.searched and not s.plan_failed
    sides = [m.direction for m in s.trace if m.direction in (L, R)]
    assert sides[0] == R and L in sides[1:4]            # right first, then the mirrored side


def test_forward_plan_move_runs_on_to_contact_before_its_turn():
    # the plan met the wall after 1 cell; here it is 2 cells away: fm runs on, no search
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Move
    lower = '...G...\n.......\n#####..\n.......\n.......\n...S...'
    plan = ActionPlan((Move(F, 1), Move(R, 2), Move(F, 3), Move(L, 2)), 8.0)
    s, _ = episode(scenario_from_text('low', lower), Planner(seed=1), plan=plan)
    assert s.reached_goal and not s.searched and s.corrections >= 1
    assert s.path_length == shortest_path_length(scenario_from_text('low', lower).grid,
                                                 (5, 3), (0, 3))


def test_replanning_field_is_reused_until_a_new_obstacle_is_known():
    scen = scenario_from_text('wall', WALL)
    p = Planner(seed=1)
    p.begin_episode(scen.start, scen.goal, REC)
    reading = VisionSensor().sense(scen.grid, scen.start)
    p._remember(reading)
    first = p._replan_move(reading)
    field = p._field
    assert p._replan_move(reading) == first and p._field is field      # cached
    p.known_blocked.add((scen.start[0] - 1, scen.start[1]))            # a new obstacle ahead
    moved = p._replan_move(reading)
    assert p._field is not field and moved.direction in (L, R)


# --- re-targeting a recalled plan by the structure view (beyond the paper) ------------------

def _view_of(text: str):
    scen = scenario_from_text('v', text)
    vision = VisionSensor()
    return scen, vision.structure_view(scen.grid, scen.start), vision.robot_cell


OFFSET = WALL.replace('.....#########......', '...........#######..')   # columns 11-17


def test_shorter_side_and_clearance_read_the_view():
    from artplan_ros.core.planner import shorter_side, view_clearance
    _, view, robot = _view_of(OFFSET)          # the bar spans columns 11-17, the robot is in 9
    assert view_clearance(view, robot, L) is None and shorter_side(view, robot) is None
    _, view, robot = _view_of(WALL)            # columns 5-13 from column 9: 5 left, 5 right
    assert view_clearance(view, robot, L) == 5 and view_clearance(view, robot, R) == 5
    assert shorter_side(view, robot) is None
    lopsided = WALL.replace('.....#########......', '...#########........')  # columns 3-11
    _, view, robot = _view_of(lopsided)
    assert view_clearance(view, robot, R) == 3 and view_clearance(view, robot, L) == 7
    assert shorter_side(view, robot) == R
    pocket = lopsided.splitlines()
    pocket[11] = '...........#........'                 # a leg below the bar's right end
    _, view, robot = _view_of('\n'.join(pocket))
    assert view_clearance(view, robot, R) is None and shorter_side(view, robot) == L


def numpy_view_clearance(view, robot, side):
    """planner.view_clearance as it was written in numpy (before it read the view as lists)."""
    v = np.asarray(view).astype(bool)
    r, c = int(robot[0]), int(robot[1])
    if not 0 <= c < v.shape[1]:
        return None
    ahead = np.nonzero(v[:max(0, min(r, v.shape[0])), c])[0]
    if ahead.size == 0:
        return None
    contact, step = int(ahead[-1]), (-1 if side == L else 1)
    below = v[contact + 1] if contact + 1 < v.shape[0] else np.zeros(v.shape[1], dtype=bool)
    k = 1
    while 0 <= c + k * step < v.shape[1]:
        if below[c + k * step]:
            return None
        if not v[contact, c + k * step]:
            return k
        k += 1
    return None


def test_view_clearance_on_lists_is_the_numpy_one():
    """On random views and robot cells (in and out of the view): the same clearance either way."""
    from artplan_ros.core.planner import view_clearance, view_rows
    rng = np.random.default_rng(3)
    found = 0
    for _ in range(3000):
        n, m = (int(x) for x in rng.integers(1, 12, 2))
        view = (rng.random((n, m)) < rng.random() * 0.6).astype(np.uint8)
        robot = (int(rng.integers(-2, n + 3)), int(rng.integers(-2, m + 2)))
        for side in (L, R):
            want = numpy_view_clearance(view, robot, side)
            assert view_clearance(view, robot, side) == want
            assert view_clearance(view_rows(view), robot, side) == want
            found += want is not None
    assert found > 500


def _plan_left(n: int):
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Move
    return ActionPlan((Move(F, 7), Move(L, n), Move(F, 10), Move(R, n)), 0.0, 0)


@pytest.mark.parametrize('retarget', [True, False])
def test_a_plan_going_the_long_way_round_is_mirrored_only_with_the_view(retarget):
    """
    Check that a long-way-round plan is mirrored only with the view.

    Bar 3-11, robot in 9: the plan learned 'left 4' elsewhere, too short to clear this bar on
    the left (7); with the view it goes right (3 cells, the view's clearance), without the view
    it keeps left and sidesteps on until the way is clear.
    """
    scen = scenario_from_text('lopsided', WALL.replace(
        '.....#########......', '...#########........'))
    p = Planner(seed=0, retarget=retarget)
    summary, _ = episode(scen, p, _plan_left(4), with_view=True)
    sides = [m.direction for m in summary.trace if m.direction in (L, R)]
    assert summary.reached_goal and not summary.searched and summary.used_plan
    shortest = shortest_path_length(scen.grid, scen.start, scen.goal)
    if retarget:
        assert p.retargeted and sides[0] == R
        assert summary.path_length == shortest
    else:
        assert not p.retargeted and sides[0] == L
        assert summary.path_length > shortest


def _encounters(text: str, plan, n: int, **params):
    """N encounters of one world, each following the better of the stored and the new plan."""
    from artplan_ros.core.plans import better
    scen = scenario_from_text('w', text)
    p, lengths = Planner(seed=3, **params), []
    for _ in range(n):
        s, new = episode(scen, p, plan=plan)
        assert s.reached_goal and not s.searched
        lengths.append(s.path_length)
        if new is not None and better(new, plan):
            plan = new
    return lengths, s


def test_exploration_shortens_an_overshooting_plan_over_encounters():
    """
    Check that exploration shortens an overshooting plan.

    The stored plan sidesteps 8 where 5 clears the bar: each encounter tries d - Delta first
    (eq. 2), so the path shrinks toward the shortest; without exploration it stays.
    """
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Move
    plan = ActionPlan((Move(F, 7), Move(L, 8), Move(F, 10), Move(R, 8)), 33.0)
    scen = scenario_from_text('w', WALL)
    shortest = shortest_path_length(scen.grid, scen.start, scen.goal)
    explored, last = _encounters(WALL, plan, 5)
    fixed, _ = _encounters(WALL, plan, 5, explore=False)
    assert last.explored
    assert all(b <= a for a, b in zip(explored, explored[1:]))      # never longer
    assert explored[4] < explored[1] and explored[4] - shortest < fixed[4] - shortest
    assert fixed[1] == fixed[4] > shortest


def test_exploration_that_fails_costs_nothing():
    """
    Check that failed exploration costs nothing.

    Where the stored side move is just long enough, trying d - Delta first and going on
    gives the stored plan's path exactly.
    """
    from artplan_ros.core.plans import ActionPlan
    from artplan_ros.core.types import Move
    plan = ActionPlan((Move(F, 7), Move(L, 5), Move(F, 10), Move(R, 5)), 27.0)
    explored, last = _encounters(WALL, plan, 2)
    fixed, _ = _encounters(WALL, plan, 2, explore=False)
    assert last.explored and explored == fixed


def test_a_plan_whose_side_move_clears_the_obstacle_is_not_mirrored():
    """
    Check that a plan whose side move clears the obstacle is kept.

    The same bar with a plan that goes 'left 7': it clears the bar on its own side, so the
    experience wins over the view's shorter side.
    """
    scen = scenario_from_text('lopsided', WALL.replace(
        '.....#########......', '...#########........'))
    p = Planner(seed=0)
    summary, _ = episode(scen, p, _plan_left(7), with_view=True)
    assert summary.reached_goal and not p.retargeted
    assert [m.direction for m in summary.trace if m.direction in (L, R)][0] == L


def _episodes_recorded(scenarios, defer: bool):
    """Run `scenarios` with one planner and experience; defer: the lock-step node's order."""
    from artplan_ros.core.experience import Experience

    planner, experience, vision = Planner(1), Experience(), VisionSensor()
    out = []
    for sc in scenarios:
        world = WorkSpace(sc)
        view = vision.structure_view(sc.grid, sc.start)
        recognition, plan = experience.recall(view)
        planner.begin_episode(sc.start, sc.goal, recognition, plan, view=view,
                              view_robot=vision.robot_cell)
        reading = vision.sense(world.cells, sc.start)
        passed = {tuple(sc.start)}
        while (move := planner.decide(reading)) is not None:
            if defer:
                planner.record_step()       # after the move is out, as nodes/planner does
            (r, c), (dr, dc) = world.position, move.direction.delta
            outcome = world.apply(move)
            passed.update((r + dr * k, c + dc * k) for k in range(1, outcome.moved + 1))
            planner.observe(outcome, record=not defer)
            reading = vision.sense(world.cells, outcome.position)
        record = (list(planner.rewards), list(planner.distances))   # finish records the last
        summary, new_plan = planner.finish()
        assert planner.walked == passed and len(planner.rewards) == summary.moves
        out.append((summary, new_plan, planner.rewards, planner.distances, set(planner.walked),
                    record[0] == planner.rewards or defer))
        experience.commit(recognition.class_id, new_plan, summary.path_length,
                          summary.reached_goal, summary.plan_failed_at is not None)
    return out


def test_observe_with_its_record_deferred_gives_the_same_episodes():
    """
    observe(record=False) + record_step (the planner node, after the next move is out).

    The same summaries (total reward U, eq. 1), plans, rewards, distances and walked cells
    (the structure memory's walk, read by later episodes) as observe's own record.
    """
    from artplan_ros.core.scenarios import load_scenarios
    from pathlib import Path

    scen = load_scenarios(Path(__file__).resolve().parents[2] / 'config' / 'scenarios'
                          / 'training.yaml')[:40]
    now, later = _episodes_recorded(scen, False), _episodes_recorded(scen, True)
    assert sum(len(e[2]) for e in now) > 100          # steps were taken and recorded
    assert [e[:5] for e in later] == [e[:5] for e in now]
    assert all(e[5] for e in now)                     # observe's own record is at once


def test_a_deferred_record_is_taken_by_the_next_observe_and_by_finish():
    """Without record_step the next observe and finish record the waiting step themselves."""
    sc = scenario_from_text('wall', WALL)
    runs = []
    for record in (True, False):
        planner, world, vision = Planner(3), WorkSpace(sc), VisionSensor()
        planner.begin_episode(sc.start, sc.goal, REC, None)
        reading = vision.sense(world.cells, sc.start)
        while (move := planner.decide(reading)) is not None:
            outcome = world.apply(move)
            planner.observe(outcome, record=record)
            reading = vision.sense(world.cells, outcome.position)
        summary, plan = planner.finish()
        runs.append((summary, plan, planner.rewards, planner.distances, planner.walked))
    assert len(runs[0][2]) == len(runs[0][0].trace) > 0
    assert runs[1] == runs[0]
