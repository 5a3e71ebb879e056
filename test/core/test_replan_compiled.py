# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The compiled replanning search (core.replan) gives exactly the Python search's episodes.

Whole episodes, tabula rasa and in families that recall, correct and replay plans, with
a few planner parameter variants, on bench.scaling's 128x128 and 256x256 worlds (the worst
ones among them) and smaller seeded worlds: once with planner._a_star / _link_way and once
with core.replan's kernel; every move, branch, summary, synthesised plan, the learnt h and
the kept way at every step must be the same. A frame that forgets its learnt h before each
search (still shortest ways, other ties) is caught. The compiled plan synthesis path
(core.replan.forward_first_moves) and planner._view_cells are checked against the
straightforward functions on random inputs.
"""

from __future__ import annotations

import random

from artplan_ros.core import jit
from artplan_ros.core import planner as planner_mod
from artplan_ros.core import plans
from artplan_ros.core import replan
from artplan_ros.core.experience import Experience
from artplan_ros.core.vision import VisionSensor
from artplan_ros.core.workspace import WorkSpace
from bench.path_quality import family, graph_params, make_layout
import numpy as np
import pytest

VARIANTS = (None, {'replan_after_failure': True}, {'patience': 5, 'loop_visits': 2})


def record(scenarios, seed, compiled, params=None):
    """Return everything the episodes did, with the compiled search or without it."""
    p = graph_params()
    params = {**p.get('planner', {}), **(params or {}), 'compile_replanning': compiled}
    planner = planner_mod.Planner(seed=seed, **params)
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
            ways.append(planner.replan_way())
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
def test_the_compiled_search_gives_the_same_episodes(params):
    replanned = 0
    for scen, seed in episodes_worlds():
        scenarios = scen if isinstance(scen, list) else [scen]
        want = record(scenarios, seed, False, params)
        got = record(scenarios, seed, True, params)
        assert got == want, (scenarios[0].name, seed, params)
        replanned += sum(bool(ep[2]) for ep in want)
    assert replanned >= 10              # the worlds do make the planner replan


def test_a_frame_that_forgets_its_learnt_h_is_caught(monkeypatch):
    real = replan.SearchFrame.move

    def forgetful(self, *args):
        self.cell[replan.LH::replan.NF][self.cell[replan.TL::replan.NF] == 0] = 0
        return real(self, *args)

    monkeypatch.setattr(replan.SearchFrame, 'move', forgetful)
    differ = 0
    for scen, seed in episodes_worlds():
        scenarios = scen if isinstance(scen, list) else [scen]
        moves = [[(ep[0].trace, ep[3]) for ep in record(scenarios, seed, compiled)]
                 for compiled in (True, False)]
        differ += moves[0] != moves[1]      # the moves and ways, not only the learnt h
    assert differ


def test_the_compiled_forward_first_moves_are_the_plans_ones():
    """On random free sets (ties of equally short paths everywhere): the same moves, or None."""
    rng = random.Random(0)
    found = empty = 0
    for _ in range(2000):
        n, m, p = rng.randint(2, 25), rng.randint(2, 25), rng.random() * 0.5
        free = {(r - 7, c + 3) for r in range(n) for c in range(m) if rng.random() > p}
        if not free:
            continue
        start, goal = rng.choice(sorted(free)), rng.choice(sorted(free))
        if rng.random() < 0.05:
            start = (100, 100)              # not free: None
        path = plans.forward_first_path(free, start, goal)
        want = None if path is None else plans.moves_from_cells(path)
        assert replan.forward_first_moves(free, start, goal) == want
        found += want is not None and len(want) > 3
        empty += want == []                 # start and goal alike: no move
    assert found > 400 and empty > 5


def straightforward_view_cells(view, robot, start, goal, span):
    """planner._view_cells as it was written before (one int() per coordinate)."""
    rr, rc = robot
    r0, c0 = start[0] - rr, start[1] - rc
    top = max(0, min(goal[0], start[0]) - r0)
    lo, hi = max(0, rc - span[0]), min(np.shape(view)[1], rc + span[1] + 1)
    ahead = np.asarray(view)[top:rr, lo:hi]
    return tuple({(r0 + top + int(r), c0 + lo + int(c)) for r, c in zip(*np.nonzero(ahead == x))}
                 for x in (0, 1))


def test_view_cells_are_the_straightforward_ones():
    rng = np.random.default_rng(0)
    for _ in range(1000):
        n, m = rng.integers(1, 30, 2)
        view = rng.integers(0, 2, (n, m)).astype(np.uint8)
        robot = (int(rng.integers(0, n)), int(rng.integers(0, m)))
        start, goal = (tuple(int(x) for x in rng.integers(-50, 300, 2)) for _ in range(2))
        span = tuple(int(x) for x in rng.integers(0, 30, 2))
        got = planner_mod._view_cells(view, robot, start, goal, span)
        assert got == straightforward_view_cells(view, robot, start, goal, span)
        assert all(type(x) is int for cells in got for cell in cells for x in cell)


@pytest.mark.parametrize('param', [False, True])
def test_compile_replanning_alone_chooses_the_compiled_search(param):
    """The parameter decides, whether or not numba is in use in the process."""
    scen = make_layout(128, random.Random(131)).scenario('s128')
    planner = planner_mod.Planner(seed=131, compile_replanning=param)
    planner.begin_episode(scen.start, scen.goal)
    assert jit.loaded()                   # (the module's fixture): in use, yet not chosen
    assert planner._compiled is param


def ring_search(compiled: bool, rad: int):
    """
    Return one replanning step's move, way and learnt h round a ring with one gap.

    The goal inside a ring of known obstacles of radius `rad` whose gap faces away from the
    robot: the search's open list grows past the kernel's first 256 heap entries (rad 40),
    so the arrays are grown in the middle of a search.
    """
    planner = planner_mod.Planner(seed=0, compile_replanning=compiled)
    planner.begin_episode((rad + 10, 0), (0, 0))
    ring = sorted((r, c) for r in range(-rad, rad + 1) for c in range(-rad, rad + 1)
                  if max(abs(r), abs(c)) == rad and (r, c) != (-rad, 0))
    planner.known_blocked.update(ring + [(-3 * rad, -3 * rad), (3 * rad, 3 * rad)])
    reading = VisionSensor().sense(np.zeros((1, 1), np.uint8), (0, 0))
    move = planner._replan_move(reading)
    return move, planner.replan_way(), planner.learnt_h()


@pytest.mark.parametrize('rad', [5, 40])
def test_a_search_that_outgrows_the_heap_gives_the_python_way(rad):
    want = ring_search(False, rad)
    assert ring_search(True, rad) == want
    assert len(want[2]) > (10_000 if rad == 40 else 50)     # a wide search, learnt h kept
    way, cur, steps = want[1][0], (rad + 10, 0), 0
    while way[cur] is not None:                 # round the ring, in through its gap
        cur, steps = way[cur], steps + 1
    assert cur == (0, 0) and steps == want[1][1][(rad + 10, 0)] > 4 * rad


@pytest.mark.parametrize('pushes', [0, 3, 30])
def test_keys_of_two_int64_give_the_same_searches(pushes, monkeypatch):
    """
    Keys of two int64 from the start (frames beyond replan._NARROW_CELLS) or from a push on.

    The heap's one-int64 keys hold up to replan._NARROW_PUSHES pushes a search, then the
    search goes on with keys of two (_widen); here after 0, 3 or 30 pushes, so every search
    of these episodes switches, and the ways, learnt h and moves stay the Python search's.
    """
    monkeypatch.setattr(replan, '_NARROW_PUSHES', pushes)
    assert ring_search(True, 40) == ring_search(False, 40)
    worlds = list(episodes_worlds())
    for scen, seed in worlds[:3] + worlds[5:7] + worlds[10:12]:
        scenarios = scen if isinstance(scen, list) else [scen]
        assert record(scenarios, seed, True) == record(scenarios, seed, False), seed
