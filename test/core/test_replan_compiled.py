# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The compiled replanning search (core.replan) gives exactly the Python search's episodes.

Whole episodes, tabula rasa and in families that recall, correct and replay plans, with
a few planner parameter variants, on bench.scaling's 128x128 and 256x256 worlds (the worst
ones among them) and smaller seeded worlds: once with planner._a_star / _link_way and once
with core.replan's kernel; every move, branch, summary, synthesised plan, the learnt h and
the kept way at every step must be the same. A frame that forgets its learnt h before each
search (still shortest ways, other ties) is caught.
"""

from __future__ import annotations

import random

from artplan_ros.core import jit
from artplan_ros.core import planner as planner_mod
from artplan_ros.core import replan
from artplan_ros.core.experience import Experience
from artplan_ros.core.vision import VisionSensor
from artplan_ros.core.workspace import WorkSpace
from bench.path_quality import family, graph_params, make_layout
import pytest

VARIANTS = (None, {'replan_after_failure': True}, {'patience': 5, 'loop_visits': 2})


def record(scenarios, seed, compiled, params=None, monkeypatch=None):
    """Return everything the episodes did, with the compiled search or without it."""
    monkeypatch.setattr(planner_mod, 'COMPILED_SEARCH', compiled)
    p = graph_params()
    planner = planner_mod.Planner(seed=seed, **{**p.get('planner', {}), **(params or {})})
    experience = Experience(**p.get('recognizer', {}))
    vision = VisionSensor(**p.get('vision', {}))
    out = []
    for s in scenarios:
        world = WorkSpace(s)
        view = vision.structure_view(s.grid, s.start)
        rec, plan = experience.recall(view)
        planner.begin_episode(s.start, s.goal, rec, plan, view=view, view_robot=vision.robot_cell)
        assert planner._compiled == compiled
        reading = vision.sense(world.cells, s.start)
        ways = []
        while (move := planner.decide(reading)) is not None:
            if planner._field is not None:
                ways.append((dict(planner._field[1]), dict(planner._field[2])))
            outcome = world.apply(move)
            planner.observe(outcome)
            reading = vision.sense(world.cells, outcome.position)
        learnt = planner.learnt_h()
        summary, new_plan = planner.finish()
        experience.commit(rec.class_id, new_plan, summary.path_length, summary.reached_goal,
                          summary.plan_failed_at is not None)
        out.append((summary, list(planner.branches), learnt, ways, new_plan))
    return out


def episodes_worlds():
    """Yield bench.scaling's worlds (seeds n .. n+4) and smaller ones, alone or in families."""
    for n in (128, 256):
        for seed in range(n, n + 5):
            yield make_layout(n, random.Random(seed)).scenario(f's{n}'), seed
    for n, seed in ((30, 3), (60, 5), (60, 11), (128, 7)):
        lay = make_layout(n, random.Random(seed))
        for kind in ('identical', 'shifted', 'moved'):
            yield family(lay, kind, 4, random.Random(seed)), seed


@pytest.fixture(scope='module', autouse=True)
def kernels():
    import artplan_ros.core.art  # noqa: F401 (the recognizer's kernels, as in a real process)
    jit.load_kernels()


@pytest.mark.parametrize('params', VARIANTS)
def test_the_compiled_search_gives_the_same_episodes(params, monkeypatch):
    replanned = 0
    for scen, seed in episodes_worlds():
        scenarios = scen if isinstance(scen, list) else [scen]
        want = record(scenarios, seed, False, params, monkeypatch)
        got = record(scenarios, seed, True, params, monkeypatch)
        assert got == want, (scenarios[0].name, seed, params)
        replanned += sum(bool(ep[2]) for ep in want)
    assert replanned >= 10              # the worlds do make the planner replan


def test_a_frame_that_forgets_its_learnt_h_is_caught(monkeypatch):
    real = replan.SearchFrame.replan

    def forgetful(self, *args):
        self.cell[replan.LH::6][self.cell[replan.TL::6] == 0] = 0
        return real(self, *args)

    monkeypatch.setattr(replan.SearchFrame, 'replan', forgetful)
    differ = 0
    for scen, seed in episodes_worlds():
        scenarios = scen if isinstance(scen, list) else [scen]
        moves = [[(ep[0].trace, ep[3]) for ep in record(scenarios, seed, compiled, None,
                                                        monkeypatch)]
                 for compiled in (True, False)]
        differ += moves[0] != moves[1]      # the moves and ways, not only the learnt h
    assert differ
