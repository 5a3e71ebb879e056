# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The recognizer's save per commit: the whole knowledge file against a journal record.

    python -m bench.knowledge_save [--episodes 288] [--no-write]

One experience served as the recognizer serves it (the training set's episodes
through the in-process engine, each committed with the run ledger's record: its
result row and the planner's random state), and after every commit both ways
of making the file hold it, interleaved (the order alternates), on the same
disk: the whole file as every commit did before (`persistence.save_state`:
encode, the validating re-parse, temp file + fsync + rename + fsync of the
directory) and `journal.KnowledgeStore.commit` (a record: to_state, difference,
encode, append + fdatasync; now and then the whole file). Then the parts of
each, timed alone on the final state. Appends a section to BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import random
import statistics
import tempfile
import time

from bench.common import md_table, report


def _served(episodes: int):
    """Yield the experience after each served episode (recall, commit, ledger record)."""
    from artplan_ros.core.engine import run_episode
    from artplan_ros.core.experience import Experience
    from artplan_ros.core.generator import generate_training_set
    from artplan_ros.core.ledger import rng_to_text
    from artplan_ros.core.planner import Planner
    from artplan_ros.core.vision import VisionSensor

    scenarios = generate_training_set()
    exp, planner, vision, rng = Experience(), Planner(seed=0), VisionSensor(), random.Random(0)
    for i in range(episodes):
        sc = scenarios[i % len(scenarios)]
        res = run_episode(sc, planner, exp, vision, index=i)
        t = exp.ledger.issue('run_bench', 'robot', 'train', i, res.class_id, sc.start, sc.goal)
        for _ in range(8 + res.moves):
            rng.random()
        row = json.dumps({'index': i, 'scenario': sc.name, 'path_length': res.path_length,
                          'moves': res.moves, 'reached_goal': res.reached_goal})
        exp.ledger.record('run_bench', 'robot', 'train', i, t.number, rng_to_text(rng), row,
                          True, exp.knowledge_level(), exp.n_classes)
        yield exp


def _ms(values) -> str:
    return f'{statistics.median(values) * 1e3:.3f}'


def _p90(values) -> str:
    return f'{sorted(values)[int(len(values) * 0.9)] * 1e3:.3f}'


def _alone(fn, n: int = 30) -> list[float]:
    out = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return out


def run(episodes: int, write: bool) -> dict:
    """Measure (see the module docstring), print and append the section; the numbers."""
    from artplan_ros.core import journal, persistence as kp

    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix='bench-save-', dir=Path.cwd()) as tmp:
        old_path, new_path = Path(tmp) / 'whole.json', Path(tmp) / 'journal.json'
        store = journal.KnowledgeStore(new_path)
        whole, record, full_saves, before_last = [], [], 0, None
        for i, exp in enumerate(_served(episodes)):
            def old():
                kp.save_state(old_path, exp.to_state())

            def new():
                store.commit(exp)
            pair = [(old, whole), (new, record)]
            for fn, box in (pair if i % 2 == 0 else pair[::-1]):
                t = time.perf_counter()
                fn()
                box.append(time.perf_counter() - t)
            full_saves += store.pending == 0
            if i == episodes - 2:
                before_last = kp.normalize_state(exp.to_state())
        state = exp.to_state()
        base = before_last              # a record is the last commit's difference
        data = kp.encode_state(state)
        patch = journal.diff(base, state)
        line = journal.encode_record(1, patch)
        fd = os.open(Path(tmp) / 'sync', os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        try:
            parts = [
                ('to_state (both)', _alone(exp.to_state)),
                ('whole: encode', _alone(lambda: kp.encode_state(state))),
                ('whole: validating re-parse', _alone(lambda: kp.check_state(
                    kp._decode(json.loads(data)['experience'], 'experience')))),
                ('whole: temp file, fsync, rename, fsync dir',
                 _alone(lambda: kp.write_atomic(old_path, data))),
                ('record: difference', _alone(lambda: journal.diff(base, state))),
                ('record: encode', _alone(lambda: journal.encode_record(1, patch))),
                ('record: append + fdatasync',
                 _alone(lambda: (os.write(fd, line), os.fdatasync(fd)))),
            ]
        finally:
            os.close(fd)
        sizes = (len(data), len(line))
    load1 = os.getloadavg()
    n = len(whole)
    rows = [['whole file (before)', _ms(whole), _p90(whole), f'{sum(whole):.2f}', '1.00'],
            ['journal record (now; with its full saves)', _ms(record), _p90(record),
             f'{sum(record):.2f}',
             f'{statistics.median(record) / statistics.median(whole):.2f}']]
    body = [f'{n} commits of one served experience (training set, in-process engine, run '
            f'ledger with result rows and the random state), both saves after each, '
            f'interleaved; load average {load0[0]:.1f} at the start, {load1[0]:.1f} at the '
            f'end. At the end: file {sizes[0]} bytes, a record {sizes[1]} bytes; '
            f'{full_saves} of the {n} journal commits were full saves (the first, and each '
            f'time the journal reached {journal.COMPACT_RATIO:g}x the file).', '',
            md_table(['save per commit', 'median ms', 'p90 ms', f'sum of {n} s',
                      'median vs before'], rows), '',
            'Its parts, each timed alone 30 times on the final state:', '',
            md_table(['part', 'median ms', 'p90 ms'],
                     [[name, _ms(v), _p90(v)] for name, v in parts]), '',
            'Machine: a shared 2-core VM; the disk is shared too, so the fsync rows move '
            'with what others write.']
    report('Knowledge save per commit: whole file vs journal record', '\n'.join(body),
           'bench.knowledge_save', write)
    return {'whole': whole, 'record': record, 'parts': parts}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='bench.knowledge_save',
                                 description=__doc__.strip().split('\n')[0])
    ap.add_argument('--episodes', type=int, default=288,  # at least 2
                    help="commits (default 288, the graph experiment's)")
    ap.add_argument('--no-write', action='store_true', help='do not append to BENCHMARKS.md')
    a = ap.parse_args(argv)
    run(a.episodes, not a.no_write)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
