"""Seeded generator of the default scenario sets (paper, sec. 4).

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
"""

from __future__ import annotations

import argparse
import random
from pathlib import Path

import numpy as np

from .scenarios import Scenario, dump_scenarios
from .shortest import shortest_path_length

ROWS = COLS = 20
PARADIGMS = ("wall", "offset_wall", "staggered", "culdesac", "gap", "lshape")
TRAINING_COUNTS = (23, 23, 22, 22, 22, 22)  # 134 samples (sec. 4.1)
RANDOM_COUNT = 20                             # sec. 4.2
TRAINING_SEED = 1998
RANDOM_SEED = 2024


def _box(g: np.ndarray, r0: int, r1: int, c0: int, c1: int) -> None:
    """Fill rows r0..r1 and cols c0..c1 (inclusive, clipped) with obstacle."""
    r0, r1 = max(r0, 0), min(r1, g.shape[0] - 1)
    c0, c1 = max(c0, 0), min(c1, g.shape[1] - 1)
    if r0 <= r1 and c0 <= c1:
        g[r0:r1 + 1, c0:c1 + 1] = True


def _paradigm(kind: str, rng: random.Random) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    g = np.zeros((ROWS, COLS), dtype=bool)
    sc = rng.randint(8, 11)
    start = (18, sc)
    goal = (1, sc + rng.randint(-1, 1))
    side = rng.choice((-1, 1))
    if kind == "wall":
        r = rng.randint(7, 12)
        t = rng.randint(1, 2)
        a, b = rng.randint(2, 5), rng.randint(2, 5)
        _box(g, r, r + t - 1, sc - a, sc + b)
    elif kind == "offset_wall":
        r = rng.randint(7, 12)
        t = rng.randint(1, 2)
        near, far = rng.randint(1, 2), rng.randint(5, 8)
        lo, hi = (sc - far, sc + near) if side < 0 else (sc - near, sc + far)
        _box(g, r, r + t - 1, lo, hi)
    elif kind == "staggered":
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
    elif kind == "culdesac":
        top = rng.randint(8, 11)
        depth = rng.randint(4, 5)
        a, b = rng.randint(2, 3), rng.randint(2, 3)
        _box(g, top, top, sc - a, sc + b)
        _box(g, top, top + depth, sc - a, sc - a)
        _box(g, top, top + depth, sc + b, sc + b)
        start = (top + depth - 1, sc)
    elif kind == "gap":
        r = rng.randint(8, 12)
        t = rng.randint(1, 2)
        w = rng.randint(2, 3)
        off = rng.randint(2, 5) * side
        g0 = sc + off if side > 0 else sc + off - w + 1
        _box(g, r, r + t - 1, 0, g0 - 1)
        _box(g, r, r + t - 1, g0 + w, COLS - 1)
    elif kind == "lshape":
        r = rng.randint(7, 11)
        a, b = rng.randint(3, 5), rng.randint(3, 5)
        leg = rng.randint(3, 5)
        _box(g, r, r, sc - a, sc + b)
        lc = sc + b if side > 0 else sc - a
        _box(g, r, r + leg, lc, lc)
    else:
        raise ValueError(f"unknown paradigm {kind!r}")
    g[start] = False
    g[goal] = False
    return g, start, goal


def _random_structure(rng: random.Random) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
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
    """The training samples in organised order (grouped by paradigm); all solvable, no duplicates."""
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
            out.append(Scenario(name=f"{kind}_{i:02d}", grid=g, start=start, goal=goal, paradigm=kind))
    return out


def generate_random_set(seed: int = RANDOM_SEED, count: int = RANDOM_COUNT) -> list[Scenario]:
    """Random structures without any scheme (sec. 4.2); solvable, each blocks the straight line."""
    rng = random.Random(seed)
    out: list[Scenario] = []
    while len(out) < count:
        g, start, goal = _random_structure(rng)
        if not _solvable(g, start, goal) or not g[goal[0]:start[0], start[1]].any():
            continue
        out.append(Scenario(name=f"random_{len(out) + 1:02d}", grid=g, start=start, goal=goal,
                            paradigm="random"))
    return out


def generate_smoke_set() -> list[Scenario]:
    """Three small hand-sized maps (7x7 .. 9x9) for fast tests."""
    def mk(name, rows, paradigm):
        from .scenarios import scenario_from_text
        return scenario_from_text(name, "\n".join(rows), paradigm)
    return [
        mk("smoke_open", [".....G.", ".......", ".......", ".......", ".......", ".......",
                          ".....S."], "open"),
        mk("smoke_wall", ["...G...", ".......", ".......", "..###..", ".......", ".......",
                          "...S..."], "wall"),
        mk("smoke_cup", ["....G....", ".........", ".........", "..#####..", "..#...#..",
                         "..#.S.#..", ".........", ".........", "........."], "culdesac"),
        mk("smoke_gap", [".G.....", ".......", "####.##", ".......", ".......", ".......",
                         "..S...."], "gap"),
    ]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="config/scenarios", help="output directory")
    ap.add_argument("--training-seed", type=int, default=TRAINING_SEED)
    ap.add_argument("--random-seed", type=int, default=RANDOM_SEED)
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cmd = "python -m artplan_ros.core.generator"
    (out / "training.yaml").write_text(dump_scenarios(
        generate_training_set(args.training_seed),
        header=f"134 training samples, six paradigms, organised order (paper sec. 4.1).\n"
               f"Generated by `{cmd}` (seed {args.training_seed}); do not edit by hand."))
    (out / "random.yaml").write_text(dump_scenarios(
        generate_random_set(args.random_seed),
        header=f"20 random structures (paper sec. 4.2).\n"
               f"Generated by `{cmd}` (seed {args.random_seed}); do not edit by hand."))
    (out / "smoke.yaml").write_text(dump_scenarios(
        generate_smoke_set(), header=f"Four small maps for fast tests. Generated by `{cmd}`."))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
