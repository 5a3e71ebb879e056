# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The paper's recognizer, the registered one and the graph's default, side by side.

The same default experiment (three phases, seed 0) with each recognizer, in process
(and over the node graph with --graph), plus the time of one batch fit on the 134
training views. It shows what registration buys (recognising translated structures,
more random structures solved from experience) and what it costs (fewer, coarser
classes; stored plans followed on structures they were not made for, so more
collisions). Run ``python -m bench.recognizer_presets [--graph] [--no-write]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import shutil
import tempfile
import time

from artplan_ros.core.art import PAPER_PARAMS, RECOGNIZER_DEFAULTS, REGISTERED_PARAMS, ShadowedART
from artplan_ros.core.vision import VIEW_DEFAULTS
from bench.common import interleaved_best, md_table, report
import numpy as np

#: name: (ShadowedART keywords, structure-view keywords); "default" = the graph's defaults
PRESETS = {'paper': (PAPER_PARAMS, {'view_cols': 20}),
           'registered': (REGISTERED_PARAMS, {'view_cols': 20}),
           'default': (RECOGNIZER_DEFAULTS, VIEW_DEFAULTS)}


def training_views(view: dict) -> np.ndarray:
    from artplan_ros.core.vision import VisionSensor
    from artplan_ros.experiment import read_scenarios, scenarios_dir
    return VisionSensor(**view).structure_views(read_scenarios(scenarios_dir() / 'training.yaml'))


def experiment_summary(engine_name: str, art_params: dict, view: dict, out_dir: Path) -> dict:
    """Return results.json's summary of the default experiment with these keywords."""
    from artplan_ros.experiment import (BAGS_ROOT, core_params, GraphEngine, InprocessEngine,
                                        run_experiment)
    from artplan_ros.results import summarize

    if engine_name == 'inprocess':
        params = core_params()
        params['recognizer'] = {**params.get('recognizer', {}), **art_params}
        params['vision'] = {**params.get('vision', {}), **view}
        engine = InprocessEngine(params)
    else:
        engine = GraphEngine(params={'recognizer': dict(art_params), 'vision': dict(view)})
    t0 = time.perf_counter()
    try:
        out = run_experiment(engine, seed=0, out_dir=out_dir)
    finally:
        shutil.rmtree(BAGS_ROOT / out_dir.name, ignore_errors=True)   # a graph run's bags
    summary = summarize(out.episodes)
    summary['wall_s'] = time.perf_counter() - t0
    return summary


ROWS = [
    ('classes, organised / random order', lambda s: f"{_ph(s, 'train-organized')['classes']} / "
                                                    f"{_ph(s, 'train-random')['classes']}"),
    ('same partition in both orders (ARI)',
     lambda s: s['partition_agreement']['adjusted_rand_index']),
    ('k first at its maximum, random order (paper ~65)',
     lambda s: _ph(s, 'train-random')['k_max_sample']),
    ('new classes on the 20 random structures (paper 3)', lambda s: _ph(s, 'test')['new_classes']),
    ('random structures solved from experience (paper 17)',
     lambda s: _ph(s, 'test')['solved_from_experience']),
    ('path / shortest, first encounter', lambda s: s['path_over_shortest']['first_encounter']),
    ('path / shortest, stored plan followed',
     lambda s: s['path_over_shortest']['with_experience']),
    ('collisions, all 288 episodes', lambda s: sum(p['collisions'] for p in s['phases'].values())),
    ('wall time (s)', lambda s: s['wall_s']),
]


def _ph(summary: dict, phase: str) -> dict:
    return summary['phases'][phase]


def run(graph: bool = False, write: bool = True) -> dict:
    views = {name: training_views(view) for name, (_, view) in PRESETS.items()}
    fits = interleaved_best([(name, lambda kw=kw, X=views[name]: ShadowedART(**kw).fit(X))
                             for name, (kw, _) in PRESETS.items()], repeats=5)
    engines = ['inprocess'] + (['graph'] if graph else [])
    summaries = {}
    with tempfile.TemporaryDirectory() as tmp:
        for engine in engines:
            for name, (kw, view) in PRESETS.items():
                summaries[(engine, name)] = experiment_summary(
                    engine, kw, view, Path(tmp) / f'artplan-presets-{engine}-{name}')
    body = [
        f'Registered = `core.art.REGISTERED_PARAMS` = {REGISTERED_PARAMS} '
        "(= config/recognizer-registered.yaml); paper = ShadowedART's defaults "
        '(`PAPER_PARAMS`, config/recognizer-paper.yaml), both on the 20-column view; default '
        '= '
        f"the graph's (`RECOGNIZER_DEFAULTS` {RECOGNIZER_DEFAULTS}, view {VIEW_DEFAULTS}).",
        '',
    ]
    for engine in engines:
        head = ['default experiment, seed 0, ' + engine] + list(PRESETS)
        rows = [[label] + [get(summaries[(engine, name)]) for name in PRESETS]
                for label, get in ROWS]
        body += [md_table(head, rows), '']
    body.append(
        'One batch fit (CCS + training) on the 134 training views, best of 5: '
        + ', '.join(
            f'{name} {1e3 * fits[name][0]:.1f} ms ({len(set(fits[name][1].tolist()))} classes)'
            for name in PRESETS
        )
        + '. The claims of sec. 3.2 for both: `pytest -s test/core/test_art_claims.py`.'
    )
    report("Recognizer presets: the paper's reading, registered, the default", '\n'.join(body),
           'bench.recognizer_presets', write)
    return summaries


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument('--graph', action='store_true',
                    help='also run both experiments over the node graph')
    ap.add_argument('--no-write', action='store_true', help='do not append to BENCHMARKS.md')
    a = ap.parse_args(argv)
    run(a.graph, not a.no_write)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
