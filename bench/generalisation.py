# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Section 4's generalisation trade-off: recognizer settings side by side on held-out sets.

For each setting (structure view + ShadowedART keywords) and each protocol seed, the
paper's protocol runs in process: CCS initiation, training in organised and in random
order, then the random-order robot's knowledge solving held-out random sets drawn by
the issue-13 rule from generator seeds that are neither the default random set's nor
the report's (500-504 by default). Reported per setting, as mean (min-max) over seeds:
training classes, the organised/random ARI, the random run's k plateau, new classes and
solved-from-experience per 20 held-out structures, goals reached, path over shortest
where a stored plan was followed, and the share of 1-cell shifts of the training
structures that keep their class. This is the table the default was chosen from
(docs/paper-readings.md, part 2). Run ``python -m bench.generalisation [--quick] [--no-write]``.
"""

from __future__ import annotations

import argparse
import random
import time

from artplan_ros.core.art import PAPER_PARAMS, REGISTERED_PARAMS, ShadowedART
from artplan_ros.core.engine import run_scenarios
from artplan_ros.core.experience import Experience
from artplan_ros.core.generator import generate_random_set
from artplan_ros.core.planner import Planner
from artplan_ros.core.vision import shift_views, VisionSensor
from artplan_ros.experiment import core_params, read_scenarios, scenarios_dir
from bench.common import md_table, report
import numpy as np
from sklearn.metrics import adjusted_rand_score

HELD_OUT_SEEDS = (500, 501, 502, 503, 504)
#: name: (structure-view keywords, ShadowedART keywords over the graph's defaults)
SETTINGS = {
    'default (chosen)': ({}, {}),
    'default, C_max 15': ({}, {'c_max': 15}),
    'default, rho 0.75': ({}, {'rho': 0.75}),
    'default, 8-column view': ({'view_cols': 8}, {}),
    'centroid, 8 columns, rho 0.75, depth 3, decay 0.6': (
        {'view_cols': 8}, {'rho': 0.75, 'shadow_depth': 3, 'shadow_decay': 0.6}),
    'centroid, 20 columns, rho 0.75, depth 3, decay 0.6': (
        {'view_cols': 20}, {'rho': 0.75, 'shadow_depth': 3, 'shadow_decay': 0.6}),
    'registered preset, 20 columns': ({'view_cols': 20}, dict(REGISTERED_PARAMS, c_max=33)),
    'paper reading, 20 columns, C_max 33': ({'view_cols': 20}, dict(PAPER_PARAMS, c_max=33)),
}


def shift_rate(views: np.ndarray, art_params: dict) -> float:
    """Share of the 8 one-cell shifts of each training view that trigger the view's class."""
    net = ShadowedART(**art_params)
    labels = net.fit(views)
    return float(np.mean([np.mean(net.classify_many(shift_views(views, dr, dc)) == labels)
                          for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]))


def protocol(training, held_out, seed: int, vision: dict, art: dict, planner: dict) -> dict:
    """One seed of the protocol; the held-out sets each start from the random-order knowledge."""
    sensor = VisionSensor(**vision)
    views = sensor.structure_views(training)
    runs = {}
    for name, order in (
        ('organised', list(range(len(training)))),
        ('random', random.Random(seed).sample(range(len(training)), len(training))),
    ):
        exp = Experience(**art)
        exp.initiate(views)
        res = run_scenarios([training[i] for i in order],
                            Planner(seed=seed, **planner), exp, sensor)
        runs[name] = (exp, res)
    label = {k: {r.scenario: r.class_id for r in res} for k, (_, res) in runs.items()}
    names = sorted(label['organised'])
    ks = [r.knowledge_level for r in runs['random'][1]]
    row = {'classes_org': runs['organised'][1][-1].n_classes,
           'classes_rnd': runs['random'][1][-1].n_classes,
           'ari': adjusted_rand_score([label['organised'][n] for n in names],
                                      [label['random'][n] for n in names]),
           'plateau': next(i + 1 for i, k in enumerate(ks) if k >= 0.95 * max(ks)),
           'new': [], 'solved': [], 'reached': [], 'ratio': []}
    state = runs['random'][0].to_state()
    for scenarios in held_out:
        res = run_scenarios(scenarios, Planner(seed=seed, **planner), Experience.from_state(state),
                            sensor, phase='test')
        row['new'].append(sum(r.new_class for r in res))
        row['solved'].append(sum(r.used_plan and not r.searched and r.reached_goal for r in res))
        row['reached'].append(sum(r.reached_goal for r in res))
        row['ratio'] += [r.path_length / r.shortest_path for r in res
                         if r.used_plan and r.reached_goal and r.shortest_path]
    return row


def _spread(values) -> str:
    v = np.asarray(values, dtype=float)
    fmt = (lambda x: f'{x:.0f}') if np.all(v == np.round(
        v)) and v.mean() > 2 else (lambda x: f'{x:.2f}')
    return f'{v.mean():.3g} ({fmt(v.min())}-{fmt(v.max())})'


def run(quick: bool = False, write: bool = True) -> str:
    training = read_scenarios(scenarios_dir() / 'training.yaml')
    held_seeds = HELD_OUT_SEEDS[:2] if quick else HELD_OUT_SEEDS
    held_out = [generate_random_set(seed=s) for s in held_seeds]
    seeds = (0, 1) if quick else (0, 1, 2, 3, 4)
    base = core_params()
    base_art = dict(base.get('recognizer', {}))
    rows = []
    t0 = time.perf_counter()
    for name, (vision_kw, art_kw) in SETTINGS.items():
        vision = {**base.get('vision', {}), **vision_kw}
        art = {**base_art, **art_kw}
        per = [protocol(training, held_out, s, vision, art, base.get('planner', {}))
               for s in seeds]
        art_only = {k: v for k, v in art.items() if k != 'knowledge_reading'}
        shift = shift_rate(VisionSensor(**vision).structure_views(training), art_only)
        rows.append([
            name, _spread([p['classes_org'] for p in per] + [p['classes_rnd'] for p in per]),
            f"{min(p['ari'] for p in per):.3f}", _spread([p['plateau'] for p in per]),
            _spread([x for p in per for x in p['new']]), _spread(
                [x for p in per for x in p['solved']]),
            f"{min(x for p in per for x in p['reached'])}/20",
            f"{np.mean([x for p in per for x in p['ratio']]):.3f}", f'{shift:.3f}'])
        print(name, rows[-1][1:], flush=True)
    body = (f'Protocol seeds {list(seeds)}; held-out sets from generator seeds {list(held_seeds)} '
            "(the issue-13 rule, never the default random set or the report's sets); "
            f'{time.perf_counter() - t0:.0f} s. Targets (issue 13): 15 +/- 2 classes, ARI >= 0.9, '
            'plateau <= 70, <= 5 new and >= 15 solved of 20, every goal reached, path/shortest '
            '<= 1.15, shifts >= 0.90.\n\n'
            + md_table(['setting', 'training classes', 'min ARI', 'k plateau (random order)',
                        'new of 20', 'solved of 20', 'fewest goals reached',
                        'path/shortest, plan followed', '1-cell shifts kept'], rows))
    return report('Section 4: generalisation trade-off', body, 'bench.generalisation', write)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument('--quick', action='store_true', help='2 seeds, 2 held-out sets')
    ap.add_argument('--no-write', action='store_true')
    a = ap.parse_args(argv)
    run(a.quick, write=not a.no_write)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
