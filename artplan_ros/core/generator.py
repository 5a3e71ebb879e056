# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Seeded generator of the default scenario sets (paper, sec. 4).

Six basic structure paradigms that differ in kind, each varied in obstacle
position and dimension (sec. 4.1, 134 training samples, grouped by paradigm:
the "organised" order), and a set of 20 random structures (sec. 4.2). Every
map is checked solvable by breadth-first search. Run
``python -m artplan_ros.core.generator --out config/scenarios``.

Maps are ROWS x COLS = 20 x 20; the start is near the bottom, the goal in row 1.
The paradigms (see docs/paper-readings.md):

- ``wall``: one bar across the path, roughly centred on the start column.
- ``offset_wall``: a bar over the start column reaching far to one side and
  only just past the start column on the other (one way round is short).
- ``staggered``: two staggered bars: the lower one is passed on one side, the
  upper one then blocks that side and must be passed on the other.
- ``culdesac``: a cup (U open downwards) with the robot inside: it must back
  out (backward moves) before going round.
- ``gap``: two blocks reaching the map edges with a narrow gap between them,
  off the start column.
- ``lshape``: a bar across the path with a leg hanging down on one side, so
  that side is a pocket.

The random set follows one fixed rule (the constants START_ROW .. NEAR_START,
our reading of sec. 3.1 and 4.2: "randomly generated, varying obstacle
dimensions and positions without any scheme", the goal in front of the
robot); ``random_rule_violations`` checks a map against it. The random set
made by the first rule of this project (2-5 rectangles, start and goal anywhere
near the bottom and the top) is kept as the stress set (``stress.yaml``).
"""

from __future__ import annotations

import argparse
from pathlib import Path
import random

import numpy as np

from .scenarios import dump_scenarios, Scenario
from .shortest import shortest_path_length

ROWS = COLS = 20
PARADIGMS = ('wall', 'offset_wall', 'staggered', 'culdesac', 'gap', 'lshape')
TRAINING_COUNTS = (23, 23, 22, 22, 22, 22)  # 134 samples (sec. 4.1)
RANDOM_COUNT = 20                             # sec. 4.2
TRAINING_SEED = 1998
RANDOM_SEED = 2024
STRESS_SEED = 2024
#: --random-sets K: the generator seeds RANDOM_SETS_BASE + j, j = 0..K-1
#: (files random-s<seed>.yaml)
RANDOM_SETS_BASE = 1000

#: The random-set rule (docs/paper-readings.md, "The default data"); fixed, not tuned.
START_ROW, GOAL_ROW = 18, 1
START_COLS = (5, 14)          # start column, uniform (inclusive)
GOAL_OFFSET = 2               # goal column within +/- 2 of the start column, uniform
BOX_COUNT = (1, 3)            # axis-aligned boxes per map, uniform
BOX_WIDTH = (1, 9)
BOX_HEIGHT = (1, 3)
BOX_ROWS = (3, 15)            # every box lies inside these rows, placed uniformly
NEAR_START = 3                # >= 1 obstacle cell within 3 columns of the start column


def _box(g: np.ndarray, r0: int, r1: int, c0: int, c1: int) -> None:
    """Fill rows r0..r1 and cols c0..c1 (inclusive, clipped) with obstacle."""
    r0, r1 = max(r0, 0), min(r1, g.shape[0] - 1)
    c0, c1 = max(c0, 0), min(c1, g.shape[1] - 1)
    if r0 <= r1 and c0 <= c1:
        g[r0:r1 + 1, c0:c1 + 1] = True


def _paradigm(
    kind: str, rng: random.Random
) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    g = np.zeros((ROWS, COLS), dtype=bool)
    sc = rng.randint(8, 11)
    start = (18, sc)
    goal = (1, sc + rng.randint(-1, 1))
    side = rng.choice((-1, 1))
    if kind == 'wall':
        r = rng.randint(7, 12)
        t = rng.randint(1, 2)
        a, b = rng.randint(2, 5), rng.randint(2, 5)
        _box(g, r, r + t - 1, sc - a, sc + b)
    elif kind == 'offset_wall':
        r = rng.randint(7, 12)
        t = rng.randint(1, 2)
        near, far = rng.randint(1, 2), rng.randint(5, 8)
        lo, hi = (sc - far, sc + near) if side < 0 else (sc - near, sc + far)
        _box(g, r, r + t - 1, lo, hi)
    elif kind == 'staggered':
        r1 = rng.randint(11, 13)
        r2 = rng.randint(5, 7)
        w1, w2 = rng.randint(5, 7), rng.randint(5, 7)
        # lower bar: over the start column, open on `side`
        if side > 0:
            _box(g, r1, r1, sc - w1, sc + 1)
            _box(g, r2, r2, sc, sc + 2 + w2)
        else:
            _box(g, r1, r1, sc - 1, sc + w1)
            _box(g, r2, r2, sc - 2 - w2, sc)
    elif kind == 'culdesac':
        top = rng.randint(8, 11)
        depth = rng.randint(4, 5)
        a, b = rng.randint(2, 3), rng.randint(2, 3)
        _box(g, top, top, sc - a, sc + b)
        _box(g, top, top + depth, sc - a, sc - a)
        _box(g, top, top + depth, sc + b, sc + b)
        start = (top + depth - 1, sc)
    elif kind == 'gap':
        r = rng.randint(8, 12)
        t = rng.randint(1, 2)
        w = rng.randint(2, 3)
        off = rng.randint(2, 5) * side
        g0 = sc + off if side > 0 else sc + off - w + 1
        _box(g, r, r + t - 1, 0, g0 - 1)
        _box(g, r, r + t - 1, g0 + w, COLS - 1)
    elif kind == 'lshape':
        r = rng.randint(7, 11)
        a, b = rng.randint(3, 5), rng.randint(3, 5)
        leg = rng.randint(3, 5)
        _box(g, r, r, sc - a, sc + b)
        lc = sc + b if side > 0 else sc - a
        _box(g, r, r + leg, lc, lc)
    else:
        raise ValueError(f'unknown paradigm {kind!r}')
    g[start] = False
    g[goal] = False
    return g, start, goal


def _random_structure(rng: random.Random) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    """One draw of the random-set rule (before the near-start and solvable checks)."""
    g = np.zeros((ROWS, COLS), dtype=bool)
    sc = rng.randint(*START_COLS)
    start = (START_ROW, sc)
    goal = (GOAL_ROW, sc + rng.randint(-GOAL_OFFSET, GOAL_OFFSET))
    for _ in range(rng.randint(*BOX_COUNT)):
        h, w = rng.randint(*BOX_HEIGHT), rng.randint(*BOX_WIDTH)
        r, c = rng.randint(BOX_ROWS[0], BOX_ROWS[1] - h + 1), rng.randint(0, COLS - w)
        _box(g, r, r + h - 1, c, c + w - 1)
    return g, start, goal


def _near_start(g: np.ndarray, start) -> bool:
    """At least one obstacle cell within NEAR_START columns of the start column."""
    c = start[1]
    return bool(g[:, max(c - NEAR_START, 0):c + NEAR_START + 1].any())


def _max_boxes(g: np.ndarray, cell: tuple[int, int]) -> list[tuple[int, int, int, int]]:
    """
    Return the allowed boxes (r0, r1, c0, c1) in the obstacles that hold `cell`, maximal ones only.

    A cover may always swap a box for a larger allowed box inside the
    obstacles, so searching the maximal ones is enough.
    """
    r, c = cell
    found = []
    for h in range(BOX_HEIGHT[0], BOX_HEIGHT[1] + 1):
        for w in range(BOX_WIDTH[0], BOX_WIDTH[1] + 1):
            for r0 in range(max(r - h + 1, BOX_ROWS[0]), min(r, BOX_ROWS[1] - h + 1) + 1):
                for c0 in range(max(c - w + 1, 0), min(c, COLS - w) + 1):
                    if g[r0:r0 + h, c0:c0 + w].all():
                        found.append((r0, r0 + h - 1, c0, c0 + w - 1))

    def inside(a, b):
        return a != b and b[0] <= a[0] and a[1] <= b[1] and b[2] <= a[2] and a[3] <= b[3]
    return [a for a in found if not any(inside(a, b) for b in found)]


def _box_cover(g: np.ndarray, remaining: frozenset, boxes_left: int) -> bool:
    """Whether the cells `remaining` are covered by <= boxes_left allowed boxes inside g."""
    if not remaining:
        return True
    if boxes_left == 0:
        return False
    cell = min(remaining)
    for r0, r1, c0, c1 in _max_boxes(g, cell):
        rest = frozenset(x for x in remaining if not (r0 <= x[0] <= r1 and c0 <= x[1] <= c1))
        if _box_cover(g, rest, boxes_left - 1):
            return True
    return False


def random_rule_violations(grid: np.ndarray, start, goal) -> list[str]:
    """List what in this map breaks the random-set rule (empty: it follows the rule)."""
    g = np.asarray(grid, dtype=bool)
    out = []
    if g.shape != (ROWS, COLS):
        return [f'map is {g.shape[0]}x{g.shape[1]}, not {ROWS}x{COLS}']
    if start[0] != START_ROW or not START_COLS[0] <= start[1] <= START_COLS[1]:
        out.append(
            f'start {tuple(start)} not on row {START_ROW}, columns '
            f'{START_COLS[0]}-{START_COLS[1]}')
    if goal[0] != GOAL_ROW or abs(goal[1] - start[1]) > GOAL_OFFSET:
        out.append(
            f'goal {tuple(goal)} not on row {GOAL_ROW} within {GOAL_OFFSET} columns of the start')
    if g[tuple(start)] or g[tuple(goal)]:
        out.append('start or goal is an obstacle')
    rows = np.flatnonzero(g.any(axis=1))
    if rows.size == 0:
        out.append('no obstacle')
    elif rows[0] < BOX_ROWS[0] or rows[-1] > BOX_ROWS[1]:
        out.append(f'obstacle outside rows {BOX_ROWS[0]}-{BOX_ROWS[1]}')
    elif not _box_cover(g, frozenset(map(tuple, np.argwhere(g).tolist())), BOX_COUNT[1]):
        out.append(f'obstacles are not {BOX_COUNT[0]}-{BOX_COUNT[1]} boxes of width '
                   f'{BOX_WIDTH[0]}-{BOX_WIDTH[1]} and height {BOX_HEIGHT[0]}-{BOX_HEIGHT[1]}')
    if not _near_start(g, start):
        out.append(f'no obstacle cell within {NEAR_START} columns of the start column')
    if not out and not _solvable(g, start, goal):
        out.append('not solvable')
    return out


def _stress_structure(rng: random.Random) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    """Return the first random rule of this project (kept for the stress set)."""
    g = np.zeros((ROWS, COLS), dtype=bool)
    start = (rng.randint(16, 18), rng.randint(5, 14))
    goal = (rng.randint(1, 2), rng.randint(5, 14))
    for _ in range(rng.randint(2, 5)):
        h, w = rng.randint(1, 3), rng.randint(2, 8)
        r, c = rng.randint(3, 14), rng.randint(0, COLS - w)
        _box(g, r, r + h - 1, c, c + w - 1)
    g[start] = False
    g[goal] = False
    return g, start, goal


def _solvable(g: np.ndarray, start, goal) -> bool:
    return shortest_path_length(g, start, goal) > 0


def generate_training_set(seed: int = TRAINING_SEED, counts=TRAINING_COUNTS) -> list[Scenario]:
    """Return the training samples in organised order (by paradigm); solvable, no duplicates."""
    rng = random.Random(seed)
    out: list[Scenario] = []
    for kind, count in zip(PARADIGMS, counts):
        seen: set[bytes] = set()
        while sum(1 for s in out if s.paradigm == kind) < count:
            g, start, goal = _paradigm(kind, rng)
            key = g.tobytes() + bytes(start + goal)
            if key in seen or not _solvable(g, start, goal):
                continue
            seen.add(key)
            i = len(seen)
            out.append(Scenario(name=f'{kind}_{i:02d}', grid=g,
                       start=start, goal=goal, paradigm=kind))
    return out


def generate_random_set(seed: int = RANDOM_SEED, count: int = RANDOM_COUNT) -> list[Scenario]:
    """Random structures by the random-set rule (sec. 4.2); a draw that breaks it is redrawn."""
    rng = random.Random(seed)
    out: list[Scenario] = []
    while len(out) < count:
        # boxes, start and goal follow the rule by construction
        g, start, goal = _random_structure(rng)
        if not _near_start(g, start) or not _solvable(g, start, goal):
            continue
        out.append(Scenario(name=f'random_{len(out) + 1:02d}', grid=g, start=start, goal=goal,
                            paradigm='random'))
    return out


def generate_stress_set(seed: int = STRESS_SEED, count: int = RANDOM_COUNT) -> list[Scenario]:
    """Return the stress set: the first rule's random structures (more and larger boxes)."""
    rng = random.Random(seed)
    out: list[Scenario] = []
    while len(out) < count:
        g, start, goal = _stress_structure(rng)
        if not _solvable(g, start, goal) or not g[goal[0]:start[0], start[1]].any():
            continue
        out.append(Scenario(name=f'stress_{len(out) + 1:02d}', grid=g, start=start, goal=goal,
                            paradigm='stress'))
    return out


def random_set_seeds(k: int, base: int = RANDOM_SETS_BASE) -> list[int]:
    """Return the generator seeds of `--random-sets K`: base, base + 1, ..., base + K - 1."""
    return [base + j for j in range(k)]


def random_set_text(seed: int) -> str:
    """Return a random set's scenario file text (header names the rule and the seed)."""
    return dump_scenarios(generate_random_set(seed), header=(
        f'{RANDOM_COUNT} random structures (paper sec. 4.2), the random-set rule of '
        f'docs/paper-readings.md.\nGenerated by `python -m artplan_ros.core.generator` '
        f'(seed {seed}); do not edit by hand.'))


def generate_smoke_set() -> list[Scenario]:
    """Three small hand-sized maps (7x7 .. 9x9) for fast tests."""
    def mk(name, rows, paradigm):
        from .scenarios import scenario_from_text
        return scenario_from_text(name, '\n'.join(rows), paradigm)
    return [
        mk('smoke_open', ['.....G.', '.......', '.......', '.......', '.......', '.......',
                          '.....S.'], 'open'),
        mk('smoke_wall', ['...G...', '.......', '.......', '..###..', '.......', '.......',
                          '...S...'], 'wall'),
        mk('smoke_cup', ['....G....', '.........', '.........', '..#####..', '..#...#..',
                         '..#.S.#..', '.........', '.........', '.........'], 'culdesac'),
        mk('smoke_gap', ['.G.....', '.......', '####.##', '.......', '.......', '.......',
                         '..S....'], 'gap'),
    ]


def walls_map(side: int, seed: int = 0, walls: int | None = None) -> np.ndarray:
    """
    Return a side x side obstacle grid with a few straight walls and free corners.

    A side x side obstacle grid (True = obstacle) with a few straight walls and free corners:
    a map-file work space for tests and benchmarks (bench.maps).
    """
    rng = np.random.default_rng(seed)
    g = np.zeros((side, side), bool)
    for _ in range(walls if walls is not None else max(2, side // 24)):
        r, c = int(rng.integers(2, side - 2)), int(rng.integers(2, side - 2))
        length = int(rng.integers(side // 8, side // 3))
        if rng.random() < 0.5:
            g[r, max(1, c - length // 2):min(side - 1, c + length // 2)] = True
        else:
            g[max(1, r - length // 2):min(side - 1, r + length // 2), c] = True
    g[:3, :3] = g[-3:, -3:] = g[:3, -3:] = g[-3:, :3] = False
    return g


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument('--out', default='config/scenarios', help='output directory')
    ap.add_argument('--training-seed', type=int, default=TRAINING_SEED)
    ap.add_argument('--random-seed', type=int, default=RANDOM_SEED)
    ap.add_argument('--random-sets', type=int, default=0, metavar='K',
                    help='also write K random sets random-s<seed>.yaml from the generator seeds '
                         f'BASE..BASE+K-1 (default BASE {RANDOM_SETS_BASE})')
    ap.add_argument('--random-sets-base', type=int, default=RANDOM_SETS_BASE, metavar='BASE')
    args = ap.parse_args(argv)
    if args.random_sets < 0:
        ap.error(f'--random-sets must be at least 0, got {args.random_sets}')
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cmd = 'python -m artplan_ros.core.generator'
    (out / 'training.yaml').write_text(dump_scenarios(
        generate_training_set(args.training_seed),
        header=f'134 training samples, six paradigms, organised order (paper sec. 4.1).\n'
               f'Generated by `{cmd}` (seed {args.training_seed}); do not edit by hand.'))
    (out / 'random.yaml').write_text(random_set_text(args.random_seed))
    (out / 'stress.yaml').write_text(dump_scenarios(
        generate_stress_set(), header=f'20 random structures of the first random rule (2-5 boxes, '
                                      f'goals off the start column): a stress set.\n'
                                      f'Generated by `{cmd}` (seed {STRESS_SEED}); do not edit by '
                                      f'hand.'))
    (out / 'smoke.yaml').write_text(dump_scenarios(
        generate_smoke_set(), header=f'Four small maps for fast tests. Generated by `{cmd}`.'))
    for seed in random_set_seeds(args.random_sets, args.random_sets_base):
        (out / f'random-s{seed}.yaml').write_text(random_set_text(seed))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
