# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Soak: 5,000 in-process episodes and 1,000 graph episodes; resident memory and step rate over time.

    python -m bench.soak [--inprocess 5000] [--graph 1000] [--window-in 500] [--window-graph 100]
                         [--no-write]

One robot (one Planner, one Experience) runs the training and random sets over
and over. Reported per window of episodes: the step rate (moves per wall
second) and the resident set size (VmRSS) — of this process for the in-process
engine, of every node process for the graph. The knowledge file is saved (atomically)
at the end of each window, so persistence is part of the soak. Appends a section to BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import sys
import tempfile
import time

from bench.common import md_table, report

NODES = ('world', 'vision', 'planner', 'recognizer')


def rss_kib(pid: int | str = 'self') -> int:
    """Return the VmRSS of a process in KiB (0 if it is gone)."""
    try:
        for line in Path(f'/proc/{pid}/status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
    except OSError:
        pass
    return 0


def _mib(kib: int) -> float:
    return kib / 1024.0


def scenario_cycle(n: int):
    """Return N scenarios: the training then the random set, repeated, renamed to stay unique."""
    from dataclasses import replace

    from artplan_ros.core.generator import generate_random_set, generate_training_set
    base = list(generate_training_set()) + list(generate_random_set())
    return [replace(base[i % len(base)], name=f'{base[i % len(base)].name}#{i // len(base)}')
            for i in range(n)]


def soak_inprocess(n: int, window: int, knowledge: Path) -> tuple[list[list], dict]:
    from artplan_ros.core.engine import run_episode
    from artplan_ros.core.experience import Experience
    from artplan_ros.core.persistence import save_knowledge
    from artplan_ros.core.planner import Planner
    from artplan_ros.core.vision import VisionSensor

    scenarios = scenario_cycle(n)
    exp, planner, vision = Experience(), Planner(seed=1), VisionSensor()
    run_episode(scenarios[0], Planner(seed=0), Experience(), vision)   # JIT warm-up, not counted
    rows, rss0 = [], rss_kib()
    t_win, steps, reached = time.perf_counter(), 0, 0
    for i, sc in enumerate(scenarios):
        res = run_episode(sc, planner, exp, vision, index=i)
        steps += res.moves
        reached += bool(res.reached_goal)
        if (i + 1) % window == 0 or i + 1 == n:
            save_knowledge(knowledge, exp)
            dt = time.perf_counter() - t_win
            rows.append([f'{i + 1 - (i % window)}-{i + 1}', steps, f'{steps / dt:,.0f}',
                         f'{(i % window + 1) / dt:.1f}', f'{_mib(rss_kib()):.1f}', exp.n_classes,
                         len(exp.library), f'{knowledge.stat().st_size / 1024:.0f}'])
            print('in-process', rows[-1], flush=True)
            t_win, steps = time.perf_counter(), 0
    return rows, {'rss_start': rss0, 'rss_end': rss_kib(), 'reached': reached, 'n': n}


def _node_pids(log_dir: Path) -> dict[str, int]:
    """Pids of the graph's node processes: children of the bringup started with `log_dir`."""
    procs = {}
    for d in os.listdir('/proc'):
        if not d.isdigit():
            continue
        try:
            cmd = Path(f'/proc/{d}/cmdline').read_bytes().split(b'\0')
            ppid = int(Path(f'/proc/{d}/stat').read_text().rsplit(')', 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        procs[int(d)] = (cmd, ppid)
    bringup = [p for p, (cmd, _) in procs.items()
               if b'artplan_ros.nodes.bringup' in cmd and str(log_dir).encode() in cmd]
    out = {}
    for p, (cmd, ppid) in procs.items():
        if ppid in bringup:
            for name in NODES:
                if f'artplan_ros.nodes.{name}'.encode() in cmd:
                    out[name] = p
    return out


def soak_graph(n: int, window: int, work: Path) -> tuple[list[list], dict]:
    from artplan_ros.core.scenarios import dump_scenarios
    from artplan_ros.graph import run_graph

    scen = work / 'soak.yaml'
    scen.write_text(dump_scenarios(scenario_cycle(n)), encoding='utf-8')
    out_dir = work / 'graph'
    log_dir = out_dir / 'logs'
    state = {'t': None, 'steps': 0, 'rows': [],
             'first_rss': None, 'pids': {}, 'count': 0, 'from': 2}

    def progress(res) -> None:
        now = time.perf_counter()
        state['count'] += 1
        if not state['pids'] or state['count'] % 10 == 0:
            state['pids'] = _node_pids(log_dir.resolve()) or state['pids']
        if state['t'] is None:                       # the first episode starts the clock
            state['t'] = now
            state['first_rss'] = {k: rss_kib(p) for k, p in state['pids'].items()}
            return
        state['steps'] += res.moves
        i = state['count']
        if i % window == 0 or i == n:
            dt = now - state['t']
            rss = {k: rss_kib(p) for k, p in state['pids'].items()}
            last = state.get('last_rss', {})
            rss = {k: v if v else last.get(k, 0)
                   for k, v in rss.items()}   # exited: keep its last sample
            state['rows'].append(
                [
                    f"{state['from']}-{i}",
                    state['steps'],
                    f"{state['steps'] / dt:,.0f}",
                    f"{(i - state['from'] + 1) / dt:.2f}",
                    *(f'{_mib(rss.get(k, 0)):.1f}' for k in NODES),
                ]
            )
            print('graph', state['rows'][-1], flush=True)
            state['t'], state['steps'], state['from'] = now, 0, i + 1
            state['last_rss'] = rss

    env = dict(os.environ)
    env.setdefault('ROS_DOMAIN_ID', '97')
    results = run_graph(scen, seed=1, out_dir=out_dir, knowledge=work / 'graph.knowledge.json',
                        timeout=6 * 3600, env=env, progress=progress)
    return state['rows'], {
        'rss_start': state['first_rss'] or {},
        'rss_end': state.get('last_rss', {}),
        'episodes': len(results),
        'reached': sum(r.reached_goal for r in results),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='bench.soak', description=__doc__.strip().split('\n\n')[0])
    ap.add_argument('--inprocess', type=int, default=5000)
    ap.add_argument('--graph', type=int, default=1000)
    ap.add_argument('--window-in', type=int, default=500)
    ap.add_argument('--window-graph', type=int, default=100)
    ap.add_argument('--no-write', action='store_true',
                    help='print only, do not append to BENCHMARKS.md')
    args = ap.parse_args(argv)
    body = []
    with tempfile.TemporaryDirectory(prefix='artplan-soak-') as tmp:
        work = Path(tmp)
        if args.inprocess:
            t0 = time.perf_counter()
            rows, s = soak_inprocess(args.inprocess, args.window_in,
                                     work / 'inprocess.knowledge.json')
            body.append(
                f"### In-process engine: {s['n']} episodes, one robot "
                f'({time.perf_counter() - t0:.0f} s)\n\n'
                f"Resident memory: {_mib(s['rss_start']):.1f} MiB at the start (after imports and "
                f'JIT '
                f"warm-up), {_mib(s['rss_end']):.1f} MiB at the end. Goal reached in "
                f"{s['reached']} of "
                f"{s['n']} episodes.\n\n"
                + md_table(['episodes', 'steps', 'steps/s', 'episodes/s', 'RSS MiB', 'classes N',
                            'plans', 'knowledge KiB'], rows))
        if args.graph:
            t0 = time.perf_counter()
            rows, s = soak_graph(args.graph, args.window_graph, work)
            start = ', '.join(f'{k} {_mib(v):.1f}' for k, v in s['rss_start'].items())
            end = ', '.join(f'{k} {_mib(v):.1f}' for k, v in s['rss_end'].items())
            body.append(
                f"### Graph engine: {s['episodes']} episodes over Fast DDS, 4 node processes "
                f'({time.perf_counter() - t0:.0f} s)\n\n'
                f'Resident memory per node (MiB) after the first episode: {start}; at the end: '
                f'{end}. '
                f"Goal reached in {s['reached']} of {s['episodes']} episodes. The first window "
                f'starts '
                'at the end of episode 1 (start-up excluded).\n\n'
                + md_table(['episodes', 'steps', 'steps/s', 'episodes/s',
                            *(f'{k} RSS MiB' for k in NODES)], rows))
    report('Soak: memory and step rate over 5,000 in-process and 1,000 graph episodes '
           '(bench/soak.py)',
           '\n\n'.join(body), 'bench.soak', write=not args.no_write)
    return 0


if __name__ == '__main__':
    sys.exit(main())
