# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Fleet: K = 1, 2, 4 robots on the same total scenario set, sharing one recognizer.

For each K: episodes that had to search vs solved from shared experience, total
wall time (launch of every process to the last robot's exit) and the episode span
(first to last recognizer request), the recognizer's request rate and round trip,
over the node graph (turns: deterministic, checked equal to the in-process fleet).
Beside it the same K robots each with its own experience (in-process), i.e. what
sharing saved; with --free also the concurrent schedule (not reproducible).

    python -m bench.fleet [--robots 1,2,4] [--every 6] [--limit 24] [--seed 7] [--free]
                          [--no-write]
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import sys
import tempfile

from bench.common import md_table, REPO, report

TRAINING = REPO / 'config' / 'scenarios' / 'training.yaml'


def scenario_set(every: int, limit: int, out: Path) -> tuple[Path, int]:
    """Every `every`-th training scenario (mixed paradigms), at most `limit`; written to `out`."""
    from artplan_ros.core.scenarios import dump_scenarios, load_scenarios

    items = load_scenarios(TRAINING)[::every][:limit]
    out.write_text(dump_scenarios(items), encoding='utf-8')
    return out, len(items)


def run(robots: list[int], every: int, limit: int, seed: int, free: bool, write: bool) -> str:
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.fleet import run_fleet, run_fleet_inprocess, summarize
    from bench.graph_speed import allocate_domain

    domain, lock = allocate_domain()
    os.environ.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    rows, free_rows = [], []
    with tempfile.TemporaryDirectory(prefix='bench-fleet-') as tmp:
        sfile, n = scenario_set(every, limit, Path(tmp) / 'set.yaml')
        scen = load_scenarios(sfile)
        for k in robots:
            fr = run_fleet(sfile, k, seed=seed, out_dir=Path(tmp) / f'turns-{k}', domain_id=domain)
            s = summarize(fr.episodes)
            ref = run_fleet_inprocess(scen, k, seed)
            same = [e.to_dict() for e in fr.episodes] == [e.to_dict() for e in ref]
            iso = summarize(run_fleet_inprocess(scen, k, seed, shared=False))
            q = fr.requests
            rows.append(
                [
                    k,
                    s['episodes'],
                    s['searched'],
                    s['from_experience'],
                    iso['searched'],
                    iso['from_experience'],
                    s['reached_goal'],
                    f'{fr.wall_s:.1f}',
                    f"{q['span_s']:.1f}",
                    q['requests'],
                    f"{q['rate_per_s']:.1f}",
                    f"{q['mean_round_trip_ms']:.1f}",
                    'yes' if same else 'NO',
                ]
            )
            print(rows[-1], file=sys.stderr, flush=True)
            if free and k > 1:
                ff = run_fleet(
                    sfile,
                    k,
                    seed=seed,
                    out_dir=Path(tmp) / f'free-{k}',
                    domain_id=domain,
                    schedule='free',
                )
                sf, qf = summarize(ff.episodes), ff.requests
                free_rows.append([k, sf['searched'], sf['from_experience'], sf['reached_goal'],
                                  f'{ff.wall_s:.1f}', f"{qf['span_s']:.1f}", qf['requests'],
                                  f"{qf['rate_per_s']:.1f}", f"{qf['mean_round_trip_ms']:.1f}"])
                print(free_rows[-1], file=sys.stderr, flush=True)
    lock.close()
    body = (f'Scenario set: every {every}th scenario of config/scenarios/training.yaml, {n} '
            f'scenarios '
            f'(mixed paradigms), dealt round-robin to the K robots; seed {seed} (robot i: seed + '
            f'i - 1); '
            "config/artplan.yaml values; one recognizer in /fleet, each robot's world, vision and "
            'planner '
            'in /robotN, all on one machine (localhost discovery).\n\n'
            "Schedule `turns` (robots take turns per episode; the recognizer's requests pass the "
            "sequencer in that order). 'own experience' is the same K robots each with its own "
            'recognizer (in-process): what sharing saved. Wall = launch of every process to the '
            'last '
            "robot's exit (includes start-up of 3K+1 node processes); span = first to last "
            'recognizer '
            'request; rate = requests / span; round trip = sequencer -> recognizer -> '
            'sequencer.\n\n')
    body += md_table(
        [
            'K',
            'episodes',
            'searched (shared)',
            'from shared experience',
            'searched (own experience)',
            'from own experience',
            'reached goal',
            'wall s',
            'span s',
            'requests',
            'requests/s',
            'round trip ms',
            '= in-process fleet',
        ],
        rows,
    )
    if free_rows:
        body += ('\n\nSchedule `free` (robots run concurrently; the recognizer still serialises, '
                 'but request order, hence learning, depends on timing):\n\n')
        body += md_table(
            [
                'K',
                'searched',
                'from shared experience',
                'reached goal',
                'wall s',
                'span s',
                'requests',
                'requests/s',
                'round trip ms',
            ],
            free_rows,
        )
    body += '\n'
    return report('Fleet: K robots, one shared recognizer', body, 'bench.fleet', write=write)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument('--robots', default='1,2,4', help='comma-separated fleet sizes')
    ap.add_argument('--every', type=int, default=6, help='take every n-th training scenario')
    ap.add_argument('--limit', type=int, default=24, help='at most this many scenarios')
    ap.add_argument('--seed', type=int, default=7)
    ap.add_argument('--free', action='store_true',
                    help='also run the concurrent schedule for K > 1')
    ap.add_argument('--no-write', action='store_true',
                    help='print only, do not append to BENCHMARKS.md')
    args = ap.parse_args(argv)
    run([int(k) for k in args.robots.split(',')], args.every, args.limit, args.seed, args.free,
        not args.no_write)
    return 0


if __name__ == '__main__':
    sys.exit(main())
