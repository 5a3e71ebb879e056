# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Scaling: cost of the shadowed ART and of planning over grid size.

Scaling: cost per sample of the shadowed ART over grid size (20x20..256x256) and class
count (10..1,000), and of one planning episode over map size (20x20..256x256).

ART: a ShadowedART holding N classes (weights are shadowed random grids, loaded
through ``from_state`` so building the network costs nothing) learns new samples
one at a time in working mode (``learn``: shadow transform + choice over all N
classes + update), as the recogniser does each episode. The growth exponents
are fitted in log-log space and compared with O(N x n x m).

Planning: one tabula-rasa episode of our in-process planner on seeded n x n worlds
whose start-goal line is blocked (bench.path_quality's worlds), with Bug2 timed on the
same world alongside as a reference. Until 2026-12-17 one world per size was timed (seed
n); a single world's path decides the ratio (the 256x256 one moved from 6x to 12x when
the planner's detour on it grew), so each size now times WORLDS_PER_SIZE worlds, seeds
n, n+1, ... (a fixed rule: the old world and the next seeds, none chosen), and the
target is judged on the worst of them; the old one-world reading is shown beside it.
Run ``python -m bench.scaling [--quick]``.
"""

from __future__ import annotations

import argparse
import random
import time

from bench.common import interleaved_best, md_table, report, verdict
import numpy as np


def _net(N: int, n: int, seed: int = 0):
    """Return a ShadowedART with N classes on n x n inputs (rho high: every sample is new)."""
    from artplan_ros.core.art import ShadowedART
    from bench.art_speed import grids_random

    base = ShadowedART(rho=0.999, beta=0.1)
    bases = base.shadow(grids_random(min(N, 16), n, seed)).reshape(min(N, 16), -1)
    rng = np.random.default_rng(seed)
    W = np.empty((N, n * n))
    for k in range(N):
        W[k] = np.roll(bases[k % len(bases)], int(rng.integers(0, n * n)))
    state = base.to_state()
    state.update(dim=n * n, n_classes=N, weights=W, counts=np.ones(N, dtype=np.int64),
                 input_shape=[n, n])
    return ShadowedART.from_state(state)


def art_cost(N: int, n: int, samples: int, repeats: int) -> float:
    """
    Return the seconds per learn() on a network of N classes.

    Seconds per learn() of one n x n sample on a network of N classes: the median call
    of each repeat, best repeat (robust to load spikes from other processes).
    """
    from bench.art_speed import grids_random
    X = grids_random(samples, n, seed=999)
    best = float('inf')
    for _ in range(repeats):
        net = _net(N, n)
        ts = []
        for x in X:
            t0 = time.perf_counter()
            net.learn(x)
            ts.append(time.perf_counter() - t0)
        best = min(best, float(np.median(ts)))
    return best


def slope(xs, ys) -> float:
    """Least-squares slope of log(y) over log(x)."""
    lx, ly = np.log(np.asarray(xs, float)), np.log(np.asarray(ys, float))
    return float(np.polyfit(lx, ly, 1)[0])


EPISODE_REPEATS = 40   # episodes take milliseconds: best of 40 rides out load spikes
WORLDS_PER_SIZE = 5    # seeds n .. n+4 of each size (seed n: the one world timed before)


def episode(n: int, seed: int, paired: dict | None = None, repeats: int = EPISODE_REPEATS):
    """
    Return (our seconds, Bug2 seconds, our path/shortest, moves, reached) on an n x n world.

    Best wall time of `repeats` interleaved rounds each; `paired` (when given) gets,
    under (n, seed), the median over as many more rounds of our process CPU time over Bug2's in the
    same round (CPU time leaves out the time other processes hold the core, which under load
    interrupts a 2 ms episode more often than a 0.2 ms one).
    """
    from bench.baselines.bug2 import bug2
    from bench.path_quality import make_layout, run_ours, shortest
    s = make_layout(n, random.Random(seed)).scenario(f's{n}')
    shortest(s.grid, s.start, s.goal)                       # memoised: not in the timing
    big = {'compile_replanning': True}          # the planner parameter for big maps
    contenders = [('ours', lambda: run_ours([s], seed, planner_params=big)[0]),
                  ('bug2', lambda: bug2(s.grid, s.start, s.goal))]
    best = interleaved_best(contenders, repeats)
    if paired is not None:
        rounds: dict = {}
        interleaved_best(contenders, repeats, rounds, clock=time.process_time)
        paired[(n, seed)] = float(np.median(np.divide(rounds['ours'], rounds['bug2'])))
    ep = best['ours'][1]
    return best['ours'][0], best['bug2'][0], ep.length / shortest(s.grid, s.start, s.goal), \
        ep.moves, ep.reached


def world_seeds(n: int) -> range:
    """Return the seeds of the n x n worlds timed: n (the one world of before) and the next."""
    return range(n, n + WORLDS_PER_SIZE)


def over_worlds(worlds: dict, paired: dict, n: int) -> tuple[dict, float, int, float, float]:
    """
    Return one size's ratios over its worlds: the judged reading is the worst world's.

    `worlds`: {(n, seed): episode()'s tuple}, `paired`: {(n, seed): CPU ratio}. Returns
    ({seed: ours / Bug2}, their median, the seed of the worst, the CPU ratios' median and
    their worst).
    """
    seeds = world_seeds(n)
    ratios = {seed: worlds[(n, seed)][0] / worlds[(n, seed)][1] for seed in seeds}
    cpu = [paired[(n, seed)] for seed in seeds]
    worst = max(ratios, key=ratios.get)
    return (ratios, float(np.median(list(ratios.values()))), worst, float(np.median(cpu)),
            max(cpu))


def _shortest(n: int, seed: int) -> int:
    """Return the shortest path length on episode(n, seed)'s world (memoised)."""
    from bench.path_quality import make_layout, shortest
    s = make_layout(n, random.Random(seed)).scenario(f's{n}')
    return shortest(s.grid, s.start, s.goal)


def run(quick: bool, write: bool = True) -> dict:
    sizes = (20, 32, 64, 128, 256)
    classes = (10, 100, 1000)
    repeats = 2 if quick else 3
    _net(10, 20).learn(np.zeros((20, 20), np.uint8))        # compile the kernel
    rows, cost = [], {}
    for n in sizes:
        for N in classes:
            if quick and n * n * N > 2e7:
                continue
            samples = 20 if n * n * N < 4e6 else (5 if n * n * N < 7e7 else 2)
            c = art_cost(N, n, samples, repeats)
            cost[(n, N)] = c
            rows.append([f'{n}x{n}', N, f'{c * 1e3:.3f}', f'{c / (N * n * n) * 1e9:.2f}',
                         f'{1 / c:,.0f}'])
    cells = [n * n for n in sizes]
    s_cells = {N: slope(cells, [cost[(n, N)] for n in sizes]) for N in classes
               if all((n, N) in cost for n in sizes)}
    s_N = {n: slope(classes, [cost[(n, N)] for N in classes]) for n in sizes
           if all((n, N) in cost for N in classes)}
    keys = list(cost)
    s_all = slope([N * n * n for n, N in keys], [cost[k] for k in keys])

    repeats_ep = 15 if quick else EPISODE_REPEATS
    ep_rows, ep_t, ep, paired, worlds = [], [], {}, {}, {}
    for n in sizes:
        for seed in world_seeds(n):
            worlds[(n, seed)] = episode(n, seed, paired, repeats_ep)
        t, tb, ratio, moves, ok = worlds[(n, n)]             # the one world timed before
        ep_t.append(t)
        ep[n] = (t, tb, ratio * _shortest(n, seed=n))
        ep_rows.append([f'{n}x{n}', f'{t * 1e3:.2f}', f'{tb * 1e3:.3f}', f'{t / tb:.1f}x',
                        moves, f'{ratio:.2f}', 'yes' if ok else 'no'])
    many_rows, worst = [], {}
    for n in sizes:
        seeds = world_seeds(n)
        ratios, med, w, cpu_med, cpu_worst = over_worlds(worlds, paired, n)
        worst[n] = (ratios[w], w)
        many_rows.append([
            f'{n}x{n}', f'{med:.1f}x', f'{ratios[w]:.1f}x (seed {w})', f'{cpu_med:.1f}x',
            f'{cpu_worst:.1f}x',
            ', '.join(f'{ratios[sd]:.1f}x ({worlds[(n, sd)][3]} moves, '
                      f'{worlds[(n, sd)][2]:.2f})' for sd in seeds)])
    s_ep = slope(cells, ep_t)
    grow_t, grow_path = ep[256][0] / ep[128][0], ep[256][2] / ep[128][2]
    path_like = abs(np.log(grow_t / grow_path)) < abs(np.log(grow_t / 4.0))
    targets = md_table(['target (issue 16)', 'measured', 'verdict'], [
        [f'one planning episode on {n}x{n} <= 10x Bug2, the worst of {WORLDS_PER_SIZE} worlds '
         '(the judged reading)', f'{worst[n][0]:.1f}x (seed {worst[n][1]})',
         verdict(worst[n][0] <= 10)] for n in (128, 256)] + [
        [f'the same, the one world timed before (seed {n}; old reading, for comparison)',
         f'{ep[n][0] / ep[n][1]:.1f}x', verdict(ep[n][0] <= 10 * ep[n][1])]
        for n in (128, 256)] + [
        ['episode cost grows with the path, not the area (128 -> 256: area x4; seed-n worlds)',
         f'time x{grow_t:.2f}, path x{grow_path:.2f} ({ep[128][2]:.0f} -> {ep[256][2]:.0f} '
         'cells)', verdict(path_like)]])
    body = '\n'.join([
        f"ART: seconds per `learn` of one sample (median call, best of {repeats} repeats); 'ns "
        f"per N*n*m' is that "
        'cost over classes x cells. ' + ('Quick mode skips N*n*m > 2e7. '
                                         if quick else ''), '',
        md_table(['grid', 'classes N', 'ms / sample', 'ns per N*n*m', 'samples/s'], rows), '',
        'Fitted growth (log-log slope; O(N x n x m) means 1.0 in each):', '',
        md_table(['over', 'slope'],
                 [[f'cells n*m at N={N}', f'{v:.2f}'] for N, v in s_cells.items()]
                 + [[f'classes N at {n}x{n}', f'{v:.2f}'] for n, v in s_N.items()]
                 + [['N*n*m, all points', f'{s_all:.2f}']]), '',
        'One planning episode (tabula rasa: an empty recogniser, fixed 20x20 structure view; '
        'the planner with compile_replanning: true, the parameter for big maps, whose '
        "episodes are the Python search's move for move), "
        f'best of {repeats_ep}, Bug2 timed alongside on the same world; the world of seed n '
        '(the one world this bench timed until 2026-12-17):', '',
        md_table(['map', 'ours ms', 'Bug2 ms', 'ours / Bug2', 'our moves', 'len/short',
                  'reached'], ep_rows), '',
        f'Process CPU time, median over {repeats_ep} more interleaved rounds of ours / '
        'Bug2 in the same round (CPU time leaves out the time the load holds the core): '
        + ', '.join(f'{n}x{n} {paired[(n, n)]:.1f}x' for n in sizes) + '.', '',
        f'The same on {WORLDS_PER_SIZE} worlds per size (seeds n .. n+{WORLDS_PER_SIZE - 1}, '
        'the seed-n world among them; none chosen): ours / Bug2 (best wall each), its median '
        "and worst over the worlds, the same for the paired CPU ratios, and every world's "
        'ratio (our moves, our length / the shortest):', '',
        md_table(['map', 'median', 'worst', 'CPU median', 'CPU worst', 'worlds'], many_rows),
        '',
        "Targets (judged on the worst world of each size; 'grows with the path' is met when "
        "the time's growth from 128x128 to 256x256 is nearer, in ratio, to the path's than to "
        "the area's x4):", '',
        targets, '',
        f'Episode time grows as (n*m)^{s_ep:.2f} over this range. The ART part of an episode '
        'does not grow with the map: the recogniser sees the fixed 20x20 structure view, so '
        'its cost is O(N x 20 x 20) per episode; the map size enters through the path length '
        "(more sense/decide/act steps) and the planner's goal-directed replanning, an A* search "
        'from the robot over its memory whose cost grows with the way and its detour.'])
    report('Scaling: shadowed ART and one planning episode', body, 'bench.scaling', write)
    return {'cost': cost, 'slope_cells': s_cells, 'slope_N': s_N, 'slope_all': s_all,
            'slope_episode': s_ep, 'worst': worst}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument('--quick', action='store_true')
    ap.add_argument('--no-write', action='store_true')
    a = ap.parse_args(argv)
    run(a.quick, not a.no_write)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
