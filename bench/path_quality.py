# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Path quality and cost of learning: our planner vs Bug2, LRTA* and the BFS shortest path.

Seeded worlds of 30x30 and 60x60 whose start-goal line is blocked by a main
obstacle shape (wall, offset wall, cup, L, staggered bars) plus clutter, and
three repeat families per world, each a run of encounters with one memory:

- ``identical``: the same world again;
- ``shifted``: the world with every obstacle shifted by 1-2 cells (new shift each encounter);
- ``moved``: the main shape in a new position (start and goal move sideways with it).

Metrics per method and family: success rate, path length over the shortest
(first and second encounter, and the mean after five), moves and collisions
per episode, encounters until the plan stops changing, share of later
episodes solved from a recalled plan and share of those solved without
searching again. Run ``python -m bench.path_quality [--quick]``.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import functools
import random
import statistics
import time

from artplan_ros.core.scenarios import Scenario
from artplan_ros.core.shortest import shortest_path_length
from bench.baselines.bug2 import bug2, m_line
from bench.baselines.lrta import LRTAStar, run_until_converged
from bench.common import md_table, report, verdict
import numpy as np

SIZES = (30, 60)
FAMILIES = ('identical', 'shifted', 'moved')
SHAPES = ('wall', 'offset_wall', 'cup', 'lshape', 'staggered')


_SHORTEST: dict = {}


def shortest(grid, start, goal) -> int:
    """BFS shortest 4-connected path length (the limit); memoised per world."""
    g = np.asarray(grid, dtype=bool)
    key = (g.shape, g.tobytes(), tuple(start), tuple(goal))
    if key not in _SHORTEST:
        _SHORTEST[key] = shortest_path_length(g, tuple(start), tuple(goal))
    return _SHORTEST[key]


@dataclass(frozen=True)
class Layout:
    """A world as parts: main shape boxes (relative to anchor), clutter boxes, start, goal."""

    n: int
    shape: tuple          # ((r0, r1, c0, c1), ...) relative to anchor, inclusive
    anchor: tuple
    clutter: tuple        # absolute boxes
    start: tuple
    goal: tuple
    kind: str = ''

    def grid(self) -> np.ndarray:
        g = np.zeros((self.n, self.n), dtype=bool)
        ar, ac = self.anchor
        for r0, r1, c0, c1 in self.shape:
            _fill(g, ar + r0, ar + r1, ac + c0, ac + c1)
        for r0, r1, c0, c1 in self.clutter:
            _fill(g, r0, r1, c0, c1)
        g[self.start] = False
        g[self.goal] = False
        return g

    def scenario(self, name: str) -> Scenario:
        return Scenario(name=name, grid=self.grid(), start=self.start, goal=self.goal,
                        paradigm=self.kind)


def _fill(g, r0, r1, c0, c1):
    n, m = g.shape
    r0, r1, c0, c1 = max(r0, 0), min(r1, n - 1), max(c0, 0), min(c1, m - 1)
    if r0 <= r1 and c0 <= c1:
        g[r0:r1 + 1, c0:c1 + 1] = True


def _shape(kind: str, n: int, rng: random.Random) -> tuple:
    """Boxes of a main obstacle shape relative to an anchor on the start column."""
    s = n / 30.0
    w = lambda a, b: rng.randint(max(1, round(a * s)), max(1, round(b * s)))  # noqa: E731
    side = rng.choice((-1, 1))
    if kind == 'wall':
        a, b, t = w(3, 8), w(3, 8), rng.randint(1, 2)
        return ((0, t - 1, -a, b),)
    if kind == 'offset_wall':
        near, far, t = rng.randint(1, 2), w(7, 12), rng.randint(1, 2)
        return ((0, t - 1, -far, near),) if side < 0 else ((0, t - 1, -near, far),)
    if kind == 'cup':        # U open downwards, the robot starts below it
        a, b, depth = w(3, 5), w(3, 5), w(3, 6)
        return ((0, 0, -a, b), (0, depth, -a, -a), (0, depth, b, b))
    if kind == 'lshape':
        a, b, leg = w(3, 7), w(3, 7), w(3, 6)
        lc = b if side > 0 else -a
        return ((0, 0, -a, b), (0, leg, lc, lc))
    if kind == 'staggered':
        w1, w2, gap = w(5, 9), w(5, 9), w(4, 7)
        if side > 0:
            return ((gap, gap, -w1, 1), (0, 0, 0, 2 + w2))
        return ((gap, gap, -1, w1), (0, 0, -2 - w2, 0))
    raise ValueError(kind)


def _valid(lay: Layout) -> bool:
    g = lay.grid()
    line = m_line(lay.start, lay.goal)
    blocked = any(g[c] for c in line)
    return blocked and shortest(g, lay.start, lay.goal) > 0


def make_layout(n: int, rng: random.Random, kind: str | None = None) -> Layout:
    """Return a seeded n x n world whose straight start-goal line is blocked; solvable."""
    while True:
        k = kind or rng.choice(SHAPES)
        sc = rng.randint(n // 3, 2 * n // 3)
        start = (n - 2, sc)
        goal = (1, sc + rng.randint(-max(1, n // 15), max(1, n // 15)))
        anchor = (rng.randint(n // 3, n // 2), sc)
        clutter = []
        for _ in range(rng.randint(n // 15, n // 8)):
            h, wd = rng.randint(1, 2), rng.randint(2, max(3, n // 8))
            r, c = rng.randint(2, n - 4), rng.randint(0, n - wd)
            clutter.append((r, r + h - 1, c, c + wd - 1))
        lay = Layout(n, _shape(k, n, rng), anchor, tuple(clutter), start, goal, k)
        if _valid(lay):
            return lay


def make_world(n: int, rng: random.Random) -> Scenario:
    """One benchmark world as a Scenario."""
    return make_layout(n, rng).scenario(f'w{n}')


def shifted(lay: Layout, rng: random.Random) -> Layout:
    """Every obstacle moved by the same 1-2 cells (start and goal stay)."""
    for _ in range(200):
        dr, dc = rng.randint(-2, 2), rng.randint(-2, 2)
        if (dr, dc) == (0, 0):
            continue
        new = Layout(lay.n, lay.shape, (lay.anchor[0] + dr, lay.anchor[1] + dc),
                     tuple((a + dr, b + dr, c + dc, d + dc) for a, b, c, d in lay.clutter),
                     lay.start, lay.goal, lay.kind)
        if _valid(new):
            return new
    return lay


def moved(lay: Layout, rng: random.Random) -> Layout:
    """Return the main shape in a new position; start and goal move sideways with it."""
    n = lay.n
    for _ in range(200):
        dr = rng.choice((-1, 1)) * rng.randint(2, max(3, n // 6))
        dc = rng.choice((-1, 1)) * rng.randint(3, max(4, n // 5))
        sc, gc = lay.start[1] + dc, lay.goal[1] + dc
        if not (1 <= sc < n - 1 and 1 <= gc < n - 1):
            continue
        ar = lay.anchor[0] + dr
        if not (4 <= ar <= n - 8):
            continue
        new = Layout(n, lay.shape, (ar, lay.anchor[1] + dc), lay.clutter,
                     (lay.start[0], sc), (lay.goal[0], gc), lay.kind)
        if _valid(new):
            return new
    return lay


def family(lay: Layout, kind: str, encounters: int, rng: random.Random) -> list[Scenario]:
    """Return the encounters of one repeat family; the first is always the base world."""
    out = [lay.scenario('e1')]
    for e in range(2, encounters + 1):
        var = lay if kind == 'identical' else (shifted(lay, rng) if kind == 'shifted'
                                               else moved(lay, rng))
        out.append(var.scenario(f'e{e}'))
    return out


# --- the contenders ----------------------------------------------------------------------
@dataclass
class Episode:
    reached: bool
    length: int
    shortest: int
    moves: int
    collisions: int
    plan_key: tuple
    pattern: tuple
    recalled: bool = False
    used_plan: bool = False
    searched: bool = True

    def __post_init__(self):
        # the yardstick: no path to the goal is shorter than the BFS shortest one, so a
        # ratio below 1 is a bug of the method or of the world, never a result
        if self.reached and self.length < self.shortest:
            raise ValueError(f'a path of {self.length} cells reached the goal, shorter than '
                             f'the shortest path ({self.shortest}): a bug, not a result')

    @property
    def ratio(self) -> float:
        return self.length / self.shortest


@functools.lru_cache(maxsize=1)
def graph_params() -> dict:
    """
    Return config/artplan.yaml's core arguments, read once per process.

    Parsing the YAML costs about 5 ms, more than a whole episode on a 256x256 map:
    bench.scaling times one run_ours call per episode, so the file is read once.
    """
    from artplan_ros.experiment import core_params
    return core_params()


def run_ours(
    scenarios: list[Scenario], seed: int, art_params: dict | None = None,
    planner_params: dict | None = None
) -> list[Episode]:
    """
    Run our planner across the encounters.

    Our planner with one Planner + Experience across the encounters (lock-step, in process),
    with the graph's defaults (config/artplan.yaml); art_params: ShadowedART keywords that
    replace the default recognizer (with the full 20-column view, as the presets were made);
    planner_params: Planner keywords over the file's.
    """
    from artplan_ros.core.experience import Experience
    from artplan_ros.core.planner import Planner
    from artplan_ros.core.vision import VisionSensor
    from artplan_ros.core.workspace import WorkSpace
    p = graph_params()
    vision_kw = p.get('vision', {}) if art_params is None else {
        **p.get('vision', {}), 'view_cols': 20}
    planner = Planner(seed=seed, **{**p.get('planner', {}), **(planner_params or {})})
    experience = Experience(**(p.get('recognizer', {}) if art_params is None else art_params))
    vision = VisionSensor(**vision_kw)
    out = []
    for s in scenarios:
        world = WorkSpace(s)
        view = vision.structure_view(s.grid, s.start)
        rec, plan = experience.recall(view)
        planner.begin_episode(s.start, s.goal, rec, plan, view=view, view_robot=vision.robot_cell)
        reading = vision.sense(world.cells, s.start)       # as core.engine.run_episode
        while (move := planner.decide(reading)) is not None:
            outcome = world.apply(move)
            planner.observe(outcome)
            reading = vision.sense(world.cells, outcome.position)
        summary, new_plan = planner.finish()
        experience.commit(rec.class_id, new_plan, summary.path_length, summary.reached_goal,
                          summary.plan_failed_at is not None)
        key = tuple((int(m.direction), m.distance) for m in summary.trace)
        out.append(
            Episode(
                summary.reached_goal,
                summary.path_length,
                shortest(s.grid, s.start, s.goal),
                summary.moves,
                summary.collisions,
                key,
                _runs(k[0] for k in key),
                plan is not None,
                summary.used_plan,
                summary.searched,
            )
        )
    return out


def run_bug2(scenarios: list[Scenario], seed: int) -> list[Episode]:
    """Bug2: no memory, every encounter from scratch."""
    out = []
    for s in scenarios:
        r = bug2(s.grid, s.start, s.goal)
        out.append(Episode(r.reached_goal, r.path_length, shortest(s.grid, s.start, s.goal),
                           r.moves, r.collisions, tuple(r.path), _cells_pattern(r.path)))
    return out


def run_lrta(scenarios: list[Scenario], seed: int) -> list[Episode]:
    """LRTA*: h persists across encounters while the goal stays (reset when it moves)."""
    agent = None
    out = []
    for s in scenarios:
        if agent is None or agent.goal != tuple(s.goal):
            agent = LRTAStar(s.goal, seed=seed)
        t = agent.trial(s.grid, s.start)
        out.append(Episode(t.reached_goal, t.path_length, shortest(s.grid, s.start, s.goal),
                           t.moves, t.collisions, tuple(t.path), _cells_pattern(t.path)))
    return out


def run_ours_registered(scenarios: list[Scenario], seed: int) -> list[Episode]:
    """run_ours with the registered recognizer (core.art.REGISTERED_PARAMS, beyond the paper)."""
    from artplan_ros.core.art import REGISTERED_PARAMS
    return run_ours(scenarios, seed, REGISTERED_PARAMS)


def run_ours_paper(scenarios: list[Scenario], seed: int) -> list[Episode]:
    """run_ours with the paper's reading of the recognizer (core.art.PAPER_PARAMS, 20 columns)."""
    from artplan_ros.core.art import PAPER_PARAMS
    return run_ours(scenarios, seed, PAPER_PARAMS)


def run_ours_no_tries(scenarios: list[Scenario], seed: int) -> list[Episode]:
    """run_ours without the tries for a shorter way (explore_budget 0: as before issue 16)."""
    return run_ours(scenarios, seed, planner_params={'explore_budget': 0.0})


def run_ours_no_shortcuts(scenarios: list[Scenario], seed: int) -> list[Episode]:
    """run_ours with a recalled plan followed as stored (shortcut_reach 0: no sensed shortcuts)."""
    return run_ours(scenarios, seed, planner_params={'shortcut_reach': 0})


def run_ours_no_pocket_turn(scenarios: list[Scenario], seed: int) -> list[Episode]:
    """run_ours without the earlier turn past a pocket (pocket_turn off, core.tries)."""
    return run_ours(scenarios, seed, planner_params={'pocket_turn': False})


def run_ours_offset_mirrored(scenarios: list[Scenario], seed: int) -> list[Episode]:
    """run_ours with the view judged at a plan's first side move (retarget_past_offset off)."""
    return run_ours(scenarios, seed, planner_params={'retarget_past_offset': False})


def run_ours_replan_after_failure(scenarios: list[Scenario], seed: int) -> list[Episode]:
    """run_ours with the replanning after a failed plan (replan_after_failure on)."""
    return run_ours(scenarios, seed, planner_params={'replan_after_failure': True})


def run_ours_mirror_in_pocket(scenarios: list[Scenario], seed: int) -> list[Episode]:
    """run_ours with the mirror also in a pocket (pocket_replan 0: the product before h-path8)."""
    return run_ours(scenarios, seed, planner_params={'pocket_replan': 0})


def run_ours_before_path10(scenarios: list[Scenario], seed: int) -> list[Episode]:
    """run_ours as before branch h-path10: no obstacles recalled (replan_memory 0)."""
    return run_ours(scenarios, seed, planner_params={'replan_memory': 0})


def run_ours_before_path9(scenarios: list[Scenario], seed: int) -> list[Episode]:
    """run_ours as before branch h-path9: a new class searches, R alone, no view in replanning."""
    return run_ours(scenarios, seed, planner_params={'new_class_replan': False,
                                                     'search_view_side': False,
                                                     'replan_view': False})


def run_ours_new_class_search(scenarios: list[Scenario], seed: int) -> list[Episode]:
    """run_ours with the paper's search for a new class (new_class_replan off)."""
    return run_ours(scenarios, seed, planner_params={'new_class_replan': False})


def run_ours_before_path5(scenarios: list[Scenario], seed: int) -> list[Episode]:
    """run_ours as before branch h-path5: search hand-over at the 4th stop, no back-off/run-on."""
    return run_ours(scenarios, seed, planner_params={'loop_visits': 4, 'back_off': 0,
                                                     'side_run_on': False})


def run_ours_run_on(scenarios: list[Scenario], seed: int) -> list[Episode]:
    """run_ours with the run-on to contact before every turn (turn_as_stored off)."""
    return run_ours(scenarios, seed, planner_params={'turn_as_stored': False})


#: 'ours' is the product: config/artplan.yaml, i.e. core.art.RECOGNIZER_DEFAULTS and
#: core.vision.VIEW_DEFAULTS (the target rows); the rest for comparison
METHODS = (('ours', run_ours), ('ours before h-path10', run_ours_before_path10),
           ('ours before h-path9', run_ours_before_path9),
           ('ours, search for a new class', run_ours_new_class_search),
           ('ours before h-path5', run_ours_before_path5),
           ('ours, no pocket turn', run_ours_no_pocket_turn),
           ('ours, run on to contact', run_ours_run_on),
           ('ours, retarget at the offset', run_ours_offset_mirrored),
           ('ours, no shortcuts', run_ours_no_shortcuts),
           ('ours, replan after a failed plan', run_ours_replan_after_failure),
           ('ours, mirror in a pocket', run_ours_mirror_in_pocket),
           ('ours, no tries', run_ours_no_tries),
           ('ours paper reading', run_ours_paper), ('ours registered', run_ours_registered),
           ('bug2', run_bug2), ('lrta*', run_lrta))

#: World seeds (`--seed`) looked at while developing (97-103 and 1000-1005 were the fresh
#: seeds of earlier final runs, 200-211 those of the 2nd-encounter and failed-plan work, and
#: with 1000-1005 of the search hand-over and back-off work of branch h-path5);
#: issue 16's targets are judged on FRESH_SEEDS, never looked at before their final run
#: (BENCHMARKS.md); JUDGED_SEEDS were the fresh seeds of earlier judgements (h-path4's,
#: 2026-12-17 00:30, and h-path5's, 03:10), reported again for continuity, never used to
#: choose anything. Branch h-path6 chose on DEVELOPMENT_SEEDS only (all of them); branch
#: h-path7 on all of them and the new 100-140 (added then), judged on 6000-6005 (5000-5005
#: were h-path6's fresh seeds); branch h-path8 on all DEVELOPMENT_SEEDS, judged on
#: 8000-8005 (6000-6005 were h-path7's fresh seeds); branch h-path9 on all
#: DEVELOPMENT_SEEDS, judged on 9000-9005 (8000-8005 were h-path8's fresh seeds); branch
#: h-path10 on all DEVELOPMENT_SEEDS, judged on 9300-9305 (9000-9005 were h-path9's); branch
#: h-path11 (not merged) judged on 9500-9505; 9700-9705 have not been run yet.
DEVELOPMENT_SEEDS = tuple(sorted(
    {3, 5, 7, 11, 13, 17, 29, 31, 37, 41, 43, 47, 59, 61, 67, 71, 73, 79, 83, 89, 97, 101, 103}
    | set(range(100, 141)) | set(range(200, 212)) | set(range(1000, 1006))))
JUDGED_SEEDS = (3000, 3001, 3002, 3003, 3004, 3005, 4000, 4001, 4002, 4003, 4004, 4005,
                5000, 5001, 5002, 5003, 5004, 5005, 6000, 6001, 6002, 6003, 6004, 6005,
                8000, 8001, 8002, 8003, 8004, 8005, 9000, 9001, 9002, 9003, 9004, 9005,
                9300, 9301, 9302, 9303, 9304, 9305, 9500, 9501, 9502, 9503, 9504, 9505)
FRESH_SEEDS = (9700, 9701, 9702, 9703, 9704, 9705)


def stops_changing(keys: list[tuple]) -> int | None:
    """
    Return the encounter from which the plan stops changing.

    First encounter from which the plan is the same in every later encounter; None if the
    last two still differ.
    """
    if len(keys) < 2 or keys[-1] != keys[-2]:
        return None
    e = len(keys)
    while e > 1 and keys[e - 2] == keys[-1]:
        e -= 1
    return e


def _mean(xs):
    xs = [x for x in xs if x is not None]
    return statistics.fmean(xs) if xs else float('nan')


def summarise(runs: list[list[Episode]], family_kind: str, ours: bool) -> dict:
    """Aggregate a method's runs (one list of encounters per world)."""
    def ratio_at(i):
        return _mean([r[i].ratio for r in runs if len(r) > i and r[i].reached])
    after5 = _mean([e.ratio for r in runs for e in r[5:] if e.reached])
    eps = [e for r in runs for e in r]
    later = [e for r in runs for e in r[1:]]
    conv = []
    for r in runs:
        keys = [e.plan_key for e in r]
        if family_kind != 'identical':
            keys = [e.pattern for e in r]
        conv.append(stops_changing(keys))
    recalled = [e for e in later if e.recalled]
    from_plan = [e for e in recalled if e.used_plan and e.reached]
    out = {
        'success': sum(e.reached for e in eps) / len(eps),
        'r1': ratio_at(0), 'r2': ratio_at(1), 'r6+': after5,
        'moves': _mean([e.moves for e in eps]), 'collisions': _mean([e.collisions for e in eps]),
        'converged': sum(c is not None for c in conv) / len(conv),
        'conv_median': (statistics.median([c for c in conv if c is not None])
                        if any(c is not None for c in conv) else None),
    }
    if ours:
        out['from_plan'] = len(from_plan) / len(later) if later else float('nan')
        out['no_search'] = (sum(not e.searched for e in from_plan) / len(from_plan)
                            if from_plan else float('nan'))
    return out


def _runs(seq) -> tuple:
    """Run-length merge: consecutive equal items once."""
    out = []
    for d in seq:
        if not out or out[-1] != d:
            out.append(d)
    return tuple(out)


def _cells_pattern(path) -> tuple:
    """Direction pattern of a cell path (distances dropped), as direction indices f b l r."""
    names = {(-1, 0): 0, (1, 0): 1, (0, -1): 2, (0, 1): 3}
    return _runs(names[(b[0] - a[0], b[1] - a[1])] for a, b in zip(path, path[1:]))


def run(quick: bool, worlds: int | None = None, encounters: int | None = None,
        seed: int = 7, write: bool = True) -> dict:
    """Run every method on every family of every world; print and append the tables."""
    worlds = worlds or (3 if quick else 10)
    encounters = encounters or (6 if quick else 8)
    lrta_trials = 200 if quick else 500
    rows, conv_rows, secs = [], [], {}
    results = {}
    for n in SIZES:
        rng = random.Random(seed * 1000 + n)
        layouts = [make_layout(n, rng) for _ in range(worlds)]
        for fam in FAMILIES:
            fams = [family(lay, fam, encounters, random.Random(seed + 17 * i + n))
                    for i, lay in enumerate(layouts)]
            for name, fn in METHODS:
                t0 = time.perf_counter()
                runs = [fn(f, seed + i) for i, f in enumerate(fams)]
                secs[name] = secs.get(name, 0.0) + time.perf_counter() - t0
                s = summarise(runs, fam, name.startswith('ours'))
                results[(n, fam, name)] = s
                conv = ('-' if s['conv_median'] is None else f"{s['conv_median']:g}")
                rows.append([f'{n}x{n}', fam, name, f"{100 * s['success']:.0f}%",
                             s['r1'], s['r2'], s['r6+'], s['moves'], s['collisions'],
                             f"{100 * s['converged']:.0f}% / {conv}",
                             f"{100 * s['from_plan']:.0f}%" if 'from_plan' in s else '-',
                             f"{100 * s['no_search']:.0f}%" if 'no_search' in s else '-'])
        # LRTA* until convergence on the identical worlds (Korf's repeated trials)
        ks, r2s = [], []
        for i, lay in enumerate(layouts):
            sc = lay.scenario('c')
            trials, k = run_until_converged(sc.grid, sc.start, sc.goal, max_trials=lrta_trials,
                                            seed=seed + i)
            ks.append(k)
            r2s.append(trials[1].path_length / shortest(sc.grid, sc.start, sc.goal)
                       if len(trials) > 1 else 1.0)
        done = [k for k in ks if k is not None]
        results[(n, 'lrta_conv')] = {'median': statistics.median(done) if done else None,
                                     'converged': len(done) / len(ks), 'r2': _mean(r2s)}
        conv_rows.append([f'{n}x{n}', f'{len(done)}/{len(ks)}',
                          statistics.median(done) if done else f'>{lrta_trials}',
                          max(done) if done else '-', _mean(r2s)])
    body = _body(rows, conv_rows, results, worlds, encounters, secs, seed)
    report('Path quality: ours vs Bug2, LRTA*, BFS shortest', body, 'bench.path_quality', write)
    return results


def _targets(results: dict) -> list[list]:
    out = []
    for n, lit in ((30, 1.47), (60, 1.73)):
        b = results[(n, 'identical', 'bug2')]['r1']
        out.append(
            [f'Bug2 first encounter {n}x{n} (literature ~{lit}x)', f'{b:.2f}x', 'reference'])
        for fam in FAMILIES:
            o, bb = results[(n, fam, 'ours')], results[(n, fam, 'bug2')]
            ok = o['r2'] <= bb['r2'] and o['r6+'] <= bb['r6+']
            out.append([f'ours <= Bug2 from 2nd encounter, {n}x{n} {fam}',
                        f"ours {o['r2']:.2f}x / {o['r6+']:.2f}x vs Bug2 {bb['r2']:.2f}x / "
                        f"{bb['r6+']:.2f}x (2nd / after 5)", verdict(ok)])
            ok = o['r2'] <= 1.15
            out.append([f'ours within 15% of shortest after one encounter, {n}x{n} {fam}',
                        f"{o['r2']:.2f}x", verdict(ok)])
        o = results[(n, 'identical', 'ours')]
        out.append([f'ours within 5% of shortest after five encounters, {n}x{n} identical',
                    f"{o['r6+']:.2f}x", verdict(o['r6+'] <= 1.05)])
        ok = o['converged'] == 1.0 and (o['conv_median'] or 99) <= 4
        out.append([f'ours converges within a few encounters, {n}x{n} identical',
                    f"{100 * o['converged']:.0f}% converged, median encounter "
                    f"{o['conv_median']}", verdict(ok)])
        lc = results[(n, 'lrta_conv')]
        out.append([f'LRTA* 2nd trial / trials to converge {n}x{n} (literature ~2.3x, ~40)',
                    f"{lc['r2']:.2f}x / median {lc['median']} ({100 * lc['converged']:.0f}% "
                    f'converged)', 'reference'])
    return out


def _body(rows, conv_rows, results, worlds, encounters, secs, seed) -> str:
    head = ['map', 'family', 'method', 'success', 'len/short 1st', '2nd', 'after 5 (6th+)',
            'moves/ep', 'collisions/ep', 'plan stops changing: worlds / median enc.',
            'later eps solved from recalled plan', 'of those, no new search']
    fresh = ('a fresh seed, not looked at while developing' if seed in FRESH_SEEDS else
             'the fresh seed of an earlier judgement, not used while developing since'
             if seed in JUDGED_SEEDS else
             'looked at while developing' if seed in DEVELOPMENT_SEEDS else 'not listed')
    txt = [f'World seed {seed} ({fresh}). '
           f'{worlds} seeded worlds per size, {encounters} encounters per family; ratios are '
           'mean path length over the BFS shortest of successful episodes. Ours: a fresh '
           'Planner + Experience per family (tabula rasa at encounter 1), in-process lock-step; '
           "'ours' is the product (config/artplan.yaml: core.art.RECOGNIZER_DEFAULTS on the "
           "7-column view), 'ours paper reading' recognises with core.art.PAPER_PARAMS and "
           "'ours registered' with core.art.REGISTERED_PARAMS (both on the 20-column view); "
           "'ours before h-path10' is the product with replan_memory 0 (no obstacles "
           'recalled from earlier episodes of the class: a failed plan goes on by the search, '
           'the mirror is tried where they would shut it: the product before branch '
           "h-path10), 'ours before h-path9' is the product with new_class_replan, "
           'search_view_side '
           'and replan_view off (a new class searches by steps 0-3 on an experienced robot too, '
           "the search's side drawn by R alone, the replanning without the view's obstacles: "
           "the product before branch h-path9), 'ours, search for a new class' with "
           'new_class_replan off only; '
           "'ours before h-path5' is the product with loop_visits 4, back_off 0 and "
           'side_run_on off (the search hands over to the replanning at the 4th stop at a '
           "cell, no back-off or run-on of a plan's side move: as before branch h-path5); "
           "'ours, no tries' is the product with explore_budget 0 (no tries for a shorter "
           "way, issue 16), 'ours, no pocket turn' with pocket_turn off (no earlier turn past "
           "a pocket), 'ours, run on to contact' with turn_as_stored off (the run-on to "
           'contact before a turn also where the sensor shows the turn open), '
           "'ours, retarget at the offset' with retarget_past_offset off (the view judged at "
           "a plan's first side move even when it is an offset onto the goal column), "
           "'ours, no shortcuts' with shortcut_reach 0 (a recalled plan "
           'followed as stored, no shortcut the sensing shows), '
           "'ours, replan after a failed plan' with replan_after_failure on (the "
           "goal-directed replanning where a recalled plan fails, instead of the paper's "
           "search, steps 0-3), 'ours, mirror in a pocket' with pocket_replan 0 (a plan's "
           'side move shut at contact in a pocket is mirrored, then the search: the product '
           'before branch h-path8). '
           'Bug2 keeps no memory; LRTA* keeps h while the goal stays (reset in `moved`, where '
           'the goal moves). Moves are commands (ours: fm(d) etc.; baselines: one cell each). '
           "'Plan stops changing' compares the exact move sequence (identical family) or its "
           'direction pattern (shifted/moved, whose worlds differ each encounter).', '',
           md_table(head, rows), '', 'LRTA* repeated trials on the identical world until a '
           'trial raises no h value (then its path is a shortest one):', '',
           md_table(['map', 'converged', 'median trials', 'max trials', '2nd trial len/short'],
                    conv_rows), '',
           'Targets:', '', md_table(['target', 'measured', 'verdict'], _targets(results)), '',
           'Time spent per method (s, all families): ' + ', '.join(
               f'{k} {v:.1f}' for k, v in secs.items())]
    return '\n'.join(txt)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument('--quick', action='store_true', help='3 worlds, 6 encounters')
    ap.add_argument('--worlds', type=int)
    ap.add_argument('--encounters', type=int)
    ap.add_argument('--seed', type=int, default=7,
                    help='world seed (default 7); seeds looked at while developing: '
                    f'{", ".join(map(str, DEVELOPMENT_SEEDS))}; issue 16\'s targets are judged '
                    f'on the fresh seed(s) {", ".join(map(str, FRESH_SEEDS))}, not looked at '
                    f'yet (judged before: {", ".join(map(str, JUDGED_SEEDS))})')
    ap.add_argument('--no-write', action='store_true', help='do not append to BENCHMARKS.md')
    a = ap.parse_args(argv)
    run(a.quick, a.worlds, a.encounters, a.seed, not a.no_write)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
