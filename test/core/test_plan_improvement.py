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


def _world():
    """Return a fixed 30x30 bench world (staggered bars) whose first plans go the long way."""
    rng = random.Random(7 * 1000 + 30)
    layouts = [make_layout(30, rng) for _ in range(3)]
    return layouts[2].scenario('fixed')


def _encounters(n: int, **planner):
    """N encounters of one world with one robot (product defaults); summaries and plans."""
    p = core_params()
    scen = _world()
    robot = Planner(seed=9, **{**p.get('planner', {}), **planner})
    experience = Experience(**p.get('recognizer', {}))
    vision = VisionSensor(**p.get('vision', {}))
    out = []
    for _ in range(n):
        world = WorkSpace(scen)
        view = vision.structure_view(scen.grid, scen.start)
        rec, plan = experience.recall(view)
        robot.begin_episode(scen.start, scen.goal, rec, plan, view=view,
                            view_robot=vision.robot_cell)
        reading = vision.sense(scen.grid, scen.start)
        while (move := robot.decide(reading)) is not None:
            outcome = world.apply(move)
            robot.observe(outcome)
            reading = vision.sense(scen.grid, outcome.position)
        summary, new = robot.finish()
        experience.commit(rec.class_id, new, summary.path_length, summary.reached_goal,
                          summary.plan_failed_at is not None)
        out.append((summary, plan, experience.library.get(rec.class_id)))
    return scen, out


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

    Every episode after the first is at most (1 + explore_budget) x the best walk so far,
    and the class's stored plan never gets longer (eq. 1 keeps the better one).
    """
    _, eps = _encounters(6, explore_budget=budget)
    best = None
    for summary, _, stored in eps[1:]:
        if best is not None:
            assert summary.path_length <= best + int(budget * best)
        best = summary.path_length if best is None else min(best, summary.path_length)
    lengths = [stored.path_length for _, _, stored in eps]
    assert all(b <= a for a, b in zip(lengths, lengths[1:]))
