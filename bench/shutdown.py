# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Clean shutdown, every time.

N graph runs of the smoke scenarios, M whole graph experiments, and each node's stop time
after SIGINT.

    python -m bench.shutdown [--runs 50] [--experiments 5] [--no-write]

A run is clean when bringup (graph.run_graph) or `artplan experiment --engine
graph` exits 0 and bringup never had to kill a child ("did not stop within ...;
killing it" in its log): the stop timeout is never what ends a node after a
normal run; bringup's own line "stopped (...) in X s" gives how long its stop of the
graph took. Then world, vision, recognizer, planner and recorder are started as
separate processes, run the smoke scenarios, and each gets SIGINT in turn: the
seconds from the signal to its exit (target: < 1 s, exit code 0); and once more
with SIGINT to their common process group, as a terminal's Ctrl-C or ros2 launch
signals them all at once (the nodes then leave the graph one at a time,
common.leaving_graph). Appends a section to BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import re
import signal
import subprocess
import sys
import tempfile
import time

from bench.common import md_table, REPO, report, verdict

SMOKE = REPO / 'config' / 'scenarios' / 'smoke.yaml'
PARAMS = REPO / 'config' / 'artplan.yaml'
KILLED = 'killing it'
STOPPED = re.compile(r'\[bringup\] stopped \(.*\) in ([0-9.]+) s')


def _env(domain: int) -> dict:
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(domain),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1')
    return env


def _killed(log_dir: Path) -> list[str]:
    """Return bringup's lines about a child it had to kill, from every bringup.log in `log_dir`."""
    out = []
    for log in log_dir.rglob('bringup.log'):
        out += [ln for ln in log.read_text(errors='replace').splitlines() if KILLED in ln]
    return out


def _stop_seconds(log_dir: Path) -> list[float]:
    """Return how long each bringup's stop of the graph took, from every bringup.log."""
    return [float(m.group(1)) for log in log_dir.rglob('bringup.log')
            for m in STOPPED.finditer(log.read_text(errors='replace'))]


def graph_runs(n: int, domain: int, work: Path) -> list[dict]:
    """N run_graph calls on the smoke scenarios: exit status, killed children, wall time."""
    from artplan_ros.graph import GraphError, run_graph

    out = []
    for i in range(n):
        d = work / f'run{i}'
        t0 = time.perf_counter()
        try:
            res = run_graph(SMOKE, seed=i, out_dir=d, domain_id=domain,
                            timeout=300, env=_env(domain))
            ok, note = len(res) == 4, f'{len(res)} episodes'
        except GraphError as exc:
            ok, note = False, str(exc).splitlines()[0]
        killed = _killed(d / 'logs')
        out.append({'ok': ok and not killed, 'killed': killed, 'note': note,
                    'wall': time.perf_counter() - t0, 'stops': _stop_seconds(d / 'logs')})
        print(f"graph run {i + 1}/{n}: {'clean' if out[-1]['ok'] else 'NOT CLEAN'} "
              f"({note}; {out[-1]['wall']:.1f} s){' ' + killed[0] if killed else ''}", flush=True)
    return out


def experiments(m: int, domain: int, work: Path) -> list[dict]:
    """M `artplan experiment --engine graph` processes: exit code, killed children, wall time."""
    out = []
    for i in range(m):
        d = work / f'exp{i}'
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, '-m', 'artplan_ros', 'experiment', '--engine', 'graph',
                            '--out', str(d)], cwd=REPO, env=_env(domain), stdin=subprocess.DEVNULL,
                           capture_output=True, text=True, timeout=1800)
        killed = _killed(d)
        out.append({'ok': p.returncode == 0 and not killed, 'rc': p.returncode, 'killed': killed,
                    'wall': time.perf_counter() - t0, 'err': p.stderr.strip().splitlines()[-1:],
                    'stops': _stop_seconds(d)})
        print(f'experiment {i + 1}/{m}: exit {p.returncode}, {len(killed)} killed, '
              f"{out[-1]['wall']:.1f} s", flush=True)
    return out


def stop_times(domain: int, work: Path, together: bool = False) -> list[list]:
    """
    Send each node program SIGINT after a smoke run: seconds until it exited, its exit code.

    `together`: one SIGINT to the nodes' common process group (a terminal's Ctrl-C).
    """
    tag = 'group' if together else 'each'
    results = work / f'stop-results-{tag}.jsonl'
    common = ['--ros-args', '--params-file', str(PARAMS)]
    extra = {'world': ['-p', f'scenario_file:={SMOKE}'],
             'planner': ['-p', 'exit_when_done:=false', '-p', f'results_file:={results}'],
             'recorder': ['-p', f"bag_dir:={work / 'bags'}", '-p', f'run_name:=stop-{tag}']}
    procs = {}
    for name in ('recorder', 'recognizer', 'world', 'vision', 'planner'):
        log = open(work / f'stop-{tag}-{name}.log', 'wb')
        group = next(iter(procs.values())).pid if procs else 0     # the recorder's group
        procs[name] = subprocess.Popen(
            [sys.executable, '-m', f'artplan_ros.nodes.{name}', *common, *extra.get(name, [])],
            env=_env(domain),
            stdout=log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            cwd=REPO,
            process_group=group,
        )
        log.close()
    rows = []
    try:
        deadline = time.monotonic() + 180
        while time.monotonic() < deadline and not (
                results.exists() and len(results.read_text().splitlines()) >= 4):
            time.sleep(0.1)
        done = results.exists() and len(results.read_text().splitlines()) >= 4
        if together:
            return _stop_group(procs, done)
        for name in ('planner', 'world', 'vision', 'recognizer', 'recorder'):
            p = procs[name]
            t0 = time.perf_counter()
            p.send_signal(signal.SIGINT)
            try:
                rc = p.wait(30)
            except subprocess.TimeoutExpired:
                rc = 'still running after 30 s'
            dt = time.perf_counter() - t0
            rows.append([name, 'yes' if done else 'NO (timed out)', f'{dt:.2f}', rc,
                         verdict(rc == 0 and dt < 1.0)])
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.kill()
                p.wait()
    return rows


def _stop_group(procs: dict[str, subprocess.Popen], done: bool) -> list[list]:
    """SIGINT to the process group of `procs`: seconds until each exited, its exit code."""
    t0 = time.perf_counter()
    os.killpg(procs['recorder'].pid, signal.SIGINT)
    left, exits = dict(procs), {}
    while left and time.perf_counter() - t0 < 30:
        for name, p in list(left.items()):
            if p.poll() is not None:
                exits[name] = (time.perf_counter() - t0, p.returncode)
                del left[name]
        time.sleep(0.01)
    rows = []
    for name in procs:
        dt, rc = exits.get(name, (time.perf_counter() - t0, 'still running after 30 s'))
        rows.append([name, 'yes' if done else 'NO (timed out)', f'{dt:.2f}', rc,
                     verdict(rc == 0 and dt < 1.0)])
    return rows


def _seconds(values: list[float]) -> str:
    return f'{sum(values) / len(values):.2f} / {max(values):.2f}' if values else '-'


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog='bench.shutdown', description=__doc__.strip().split('\n\n')[0])
    ap.add_argument('--runs', type=int, default=50, help='graph runs of the smoke scenarios')
    ap.add_argument('--experiments', type=int, default=5,
                    help='whole `artplan experiment --engine graph`')
    ap.add_argument('--no-write', action='store_true',
                    help='print only, do not append to BENCHMARKS.md')
    args = ap.parse_args(argv)
    from artplan_ros.domains import allocate_domain_id

    domain, lock = allocate_domain_id()
    with tempfile.TemporaryDirectory(prefix='artplan-shutdown-') as tmp:
        work = Path(tmp)
        t0 = time.perf_counter()
        runs = graph_runs(args.runs, domain, work)
        exps = experiments(args.experiments, domain, work)
        stops = stop_times(domain, work)
        group_stops = stop_times(domain, work, together=True)
        wall = time.perf_counter() - t0
    lock.close()
    clean_runs, clean_exps = sum(r['ok'] for r in runs), sum(e['ok'] for e in exps)
    worst = [r for r in runs + exps if not r['ok']]
    body = '\n'.join(
        [
            f'{args.runs} graph runs of config/scenarios/smoke.yaml (graph.run_graph) and '
            f'{args.experiments} '
            f'whole `artplan experiment --engine graph` back to back, {wall:.0f} s in all. Clean '
            f'= '
            f'exit 0 '
            "and no child killed by bringup's stop timeout.",
            '',
            md_table(
                ['what', 'clean', 'of', 'mean wall s', "bringup's stop s (mean / max)",
                 'verdict'],
                [
                    [
                        'graph runs (smoke)',
                        clean_runs,
                        len(runs),
                        f"{sum(r['wall'] for r in runs) / max(len(runs), 1):.1f}",
                        _seconds([s for r in runs for s in r['stops']]),
                        verdict(clean_runs == len(runs)),
                    ],
                    [
                        'graph experiments',
                        clean_exps,
                        len(exps),
                        f"{sum(e['wall'] for e in exps) / max(len(exps), 1):.1f}",
                        _seconds([s for e in exps for s in e['stops']]),
                        verdict(clean_exps == len(exps)),
                    ],
                ],
            ),
            '',
            'Stop time of each node program after SIGINT (after a smoke run, nodes started '
            'directly):',
            '',
            md_table(
                ['node', 'smoke run done', 'seconds to exit', 'exit code', '< 1 s and exit 0'],
                stops,
            ),
            '',
            "The same, with one SIGINT to the five nodes' process group (a terminal's Ctrl-C):",
            '',
            md_table(
                ['node', 'smoke run done', 'seconds to exit', 'exit code', '< 1 s and exit 0'],
                group_stops,
            ),
            *(
                ['']
                + [
                    f"- not clean: {r.get('note') or r.get('err')} {r['killed'][:1]}"
                    for r in worst[:5]
                ]
                if worst
                else []
            ),
        ]
    )
    report('Clean shutdown: graph runs, graph experiments, stop after SIGINT (bench/shutdown.py)',
           body, 'bench.shutdown', write=not args.no_write)
    return 0 if not worst and all(r[-1] == 'met' for r in stops + group_stops) else 1


if __name__ == '__main__':
    sys.exit(main())
