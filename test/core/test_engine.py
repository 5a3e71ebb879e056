# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The in-process engine with the real ShadowedART: default sets, one-iteration learning."""

from pathlib import Path

from artplan_ros.core.art import ShadowedART
from artplan_ros.core.engine import run_episode, run_scenarios
from artplan_ros.core.experience import Experience
from artplan_ros.core.generator import PARADIGMS
from artplan_ros.core.planner import Planner
from artplan_ros.core.scenarios import load_scenarios
from artplan_ros.core.vision import VisionSensor
import pytest

CONFIG = Path(__file__).resolve().parents[2] / 'config' / 'scenarios'


@pytest.fixture(scope='module')
def training():
    return load_scenarios(CONFIG / 'training.yaml')


def test_smoke_set_runs_and_fills_results():
    scen = load_scenarios(CONFIG / 'smoke.yaml')
    seen = []
    res = run_scenarios(scen, Planner(seed=1), Experience(), VisionSensor(),
                        phase='smoke', start_index=10, progress=seen.append)
    assert [r.index for r in res] == list(range(10, 10 + len(scen))) and seen == res
    for r, s in zip(res, scen):
        assert r.reached_goal and r.stop_reason == 'goal' and r.phase == 'smoke'
        assert r.scenario == s.name and r.shortest_path > 0 and r.path_length >= r.shortest_path
        assert r.n_classes >= 1 and r.class_id >= 0


@pytest.mark.parametrize('paradigm', PARADIGMS)
def test_learning_in_one_iteration_on_every_paradigm(training, paradigm):
    samples = [s for s in training if s.paradigm == paradigm][:3]
    for seed, scen in enumerate(samples):
        exp, planner, vision = Experience(ShadowedART()), Planner(seed=seed), VisionSensor()
        first = run_episode(scen, planner, exp, vision, index=0)
        second = run_episode(scen, planner, exp, vision, index=1)
        assert first.reached_goal and second.reached_goal
        assert first.new_class and not second.new_class and second.class_id == first.class_id
        assert not first.used_plan and second.used_plan and not second.searched
        assert second.moves < first.moves, scen.name
        assert second.collisions <= first.collisions
        assert second.path_length <= first.path_length


def test_default_sets_every_episode_reaches_goal(training):
    rnd = load_scenarios(CONFIG / 'random.yaml')
    exp, planner, vision = Experience(), Planner(seed=11), VisionSensor()
    tr = run_scenarios(training, planner, exp, vision, phase='train')
    ts = run_scenarios(rnd, planner, exp, vision, phase='test', start_index=len(tr))
    assert all(r.reached_goal for r in tr + ts)
    assert sum(r.used_plan for r in tr) > len(tr) // 2        # experience is used
    n = [r.n_classes for r in tr + ts]
    assert n == sorted(n) and n[-1] == exp.n_classes
    assert tr[-1].knowledge_level > 1.0
    # the memory survives a plain-dict round trip
    again = Experience.from_state(exp.to_state())
    view = vision.structure_view(rnd[0].grid, rnd[0].start)
    assert again.recall(view, learn=False)[0] == exp.recall(view, learn=False)[0]
    assert again.library.plans == exp.library.plans
    assert again.knowledge_level() == pytest.approx(exp.knowledge_level())


def test_shared_experience_serves_two_robots(training):
    exp, vision = Experience(), VisionSensor()
    scen = training[0]
    a = run_episode(scen, Planner(seed=1), exp, vision)
    b = run_episode(scen, Planner(seed=2), exp, vision)
    assert not a.used_plan and b.used_plan and b.moves < a.moves
