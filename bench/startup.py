# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
A graph that starts fast: where the first second of a graph run goes, before and after.

    python -m bench.startup [--runs 3] [--baseline REF] [--no-experiment] [--no-write]

1. Breakdown (this tree): bringup on the smoke scenarios, recording (as every
   experiment does), with ARTPLAN_STARTUP_TRACE set, so bringup and every node
   write their start-up milestones (nodes/startup_trace.py); the median over the
   runs of each milestone, in seconds from the moment the kernel created bringup.
2. First episode (this tree and the baseline, side by side, interleaved): seconds
   from starting bringup to the planner's first result row, measured from outside
   (the same for code that has no trace), target < 1.5 s.
3. The default `artplan experiment` with each engine, as a user runs it (the wall of
   the command) and the experiment's own time (results.json `wall_time_s`: the
   phases, without start-up imports, initiation and output files), both trees.

The baseline is `git archive REF` (default: the merge base with main) in a
temporary folder, run with this venv. Appends a section to BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

from bench.common import md_table, REPO, report, verdict

SMOKE = REPO / 'config' / 'scenarios' / 'smoke.yaml'
#: the milestones of the breakdown, in the order they happen: (program, event, meaning)
MILESTONES = (
    ('bringup', 'imported', 'bringup: Python started, bringup imported'),
    ('bringup', 'children-started', 'bringup: launch file read, parameters checked, '
                                    'nodes started'),
    ('*', 'process-start', 'the last node process created'),
    ('*', 'imported', 'the last node imported (rclpy, messages, core)'),
    ('*', 'spinning', 'world, vision and planner constructed and spinning (the last)'),
    ('recognizer', 'spinning', 'recognizer: network and knowledge ready, spinning'),
    ('recognizer', 'warm-up-start', 'recognizer: ART kernels loading (an empty network: once '
                                    'its first classify is answered)'),
    ('recorder', 'spinning', 'recorder: bag open, spinning'),
    ('recognizer', 'warm-up-done', 'recognizer: ART kernels loaded (numba cache)'),
    ('recorder', 'ready', 'recorder: every topic matched, recorder_ready sent'),
    ('planner', 'peers-matched', 'planner: world, vision, recognizer (and recorder) matched'),
    ('planner', 'first-episode', 'planner: first episode done (its result row written)'),
)
NODES = ('recorder', 'recognizer', 'world', 'vision', 'planner')


def _env(domain: int, trace: Path | None = None, tree: Path | None = None) -> dict:
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    env.pop('ARTPLAN_STARTUP_TRACE', None)
    if trace is not None:
        env['ARTPLAN_STARTUP_TRACE'] = str(trace)
    if tree is not None and tree != REPO:
        env['PYTHONPATH'] = os.pathsep.join([str(tree), env.get('PYTHONPATH', '')]).rstrip(
            os.pathsep)
    return env


#: CPU seconds of each bringup_once run (bringup and every node), by tree, in order
CPU: dict[Path, list[float]] = {}
#: seconds from starting bringup to the second result row, by tree, in order (the first
#: episode may be answered before the recognizer's kernels are loaded; the second waits)
SECOND: dict[Path, list[float]] = {}


def _rows(path: Path) -> int:
    """Return how many whole result rows `path` holds (0 when it does not exist)."""
    try:
        return path.read_bytes().count(b'\n')
    except OSError:
        return 0


def bringup_once(tree: Path, domain: int, work: Path, trace: Path | None = None) -> float:
    """
    Start bringup (smoke scenarios, recording) in `tree`; seconds until the first result row.

    The run's CPU seconds (bringup and its nodes, the whole run) go to CPU[tree].
    """
    results = work / f'results-{time.monotonic_ns()}.jsonl'
    cmd = [sys.executable, '-m', 'artplan_ros.nodes.bringup', '--log-dir', str(work / 'logs'),
           f'scenario_file:={SMOKE}', '-p', f'results_file:={results}', '--record',
           '--bag-dir', str(work / 'bags'), '--run-name', f'r{time.monotonic_ns()}']
    cpu0 = _children_cpu()
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=tree, env=_env(domain, trace, tree),
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    first = second = None
    try:
        while proc.poll() is None and time.perf_counter() - t0 < 120:
            if second is None and results.exists() and results.stat().st_size > 0:
                rows = _rows(results)
                now = time.perf_counter() - t0
                first = now if first is None else first
                second = now if rows >= 2 else None
            time.sleep(0.005)
        proc.wait(60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    CPU.setdefault(tree, []).append(_children_cpu() - cpu0)
    now = time.perf_counter() - t0                # written in the last poll interval
    if first is None and results.exists() and results.stat().st_size > 0:
        first = now
    if second is None and _rows(results) >= 2:
        second = now
    SECOND.setdefault(tree, []).append(float('nan') if second is None else second)
    if proc.returncode != 0 or first is None:
        raise RuntimeError(f'bringup in {tree} failed (exit {proc.returncode}); logs in '
                           f"{work / 'logs'}")
    return first


def breakdown(trace: Path) -> dict[tuple[str, str], tuple[float, float]]:
    """
    Return {(program or '*', event): (seconds after bringup's process start, CPU s)}.

    The CPU seconds are those the program's process had used by then (every thread; for
    '*', those of the last program); a trace line without them counts nan.
    """
    rows = [line.split() for line in trace.read_text().splitlines() if line.strip()]
    base = min(float(r[0]) for r in rows if r[2] == 'bringup' and r[3] == 'process-start')
    out: dict[tuple[str, str], tuple[float, float]] = {}
    for t, _pid, who, event, *cpu in rows:
        key = (who, event)
        got = (float(t) - base, float(cpu[0]) if cpu else float('nan'))
        out[key] = min(out.get(key, got), got)
    for event in ('process-start', 'imported'):
        out[('*', event)] = max(out[(n, event)] for n in NODES if (n, event) in out)
    out[('*', 'spinning')] = max(out[(n, 'spinning')] for n in ('world', 'vision', 'planner'))
    return out


def _children_cpu() -> float:
    """Return the CPU seconds (user + system) of every finished descendant of this process."""
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def experiment_times(tree: Path, engine: str, domain: int,
                     work: Path) -> tuple[float, float, float]:
    """
    Time `artplan experiment --engine ENGINE` in `tree`.

    Returns (wall of the command, its results.json wall_time_s, CPU seconds of the command
    and every process it started).
    """
    out = work / f'exp-{engine}-{time.monotonic_ns()}'
    cpu0 = _children_cpu()
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, '-m', 'artplan_ros', 'experiment', '--engine', engine,
                        '--out', str(out)], cwd=tree, env=_env(domain, None, tree),
                       stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=1800)
    wall = time.perf_counter() - t0
    cpu = _children_cpu() - cpu0
    shutil.rmtree(tree / 'bags' / out.name, ignore_errors=True)      # the run's bag
    if p.returncode != 0:
        raise RuntimeError(f'experiment ({engine}) in {tree} failed: {p.stderr[-2000:]}')
    own = json.loads((out / 'results.json').read_text())['summary']['wall_time_s']
    return wall, float(own), cpu


def baseline_tree(ref: str, into: Path) -> Path:
    """Extract `git archive REF` into `into` (no worktree, nothing in .git changes)."""
    into.mkdir(parents=True, exist_ok=True)
    archive = subprocess.run(['git', 'archive', ref], cwd=REPO, capture_output=True, check=True)
    subprocess.run(['tar', '-x', '-C', str(into)], input=archive.stdout, check=True)
    return into


def _median(values) -> float:
    return statistics.median(values) if values else float('nan')


def run(runs: int, baseline: str | None, experiment: bool, write: bool,
        experiment_runs: int = 1) -> dict:
    """Measure (see the module docstring), print and append the section; the numbers."""
    from artplan_ros.domains import allocate_domain_id

    domain, handle = allocate_domain_id()
    try:
        with tempfile.TemporaryDirectory(prefix='bench-startup-') as tmp:
            work = Path(tmp)
            trees = {'this tree': REPO}
            if baseline:
                trees[f'baseline {baseline[:12]}'] = baseline_tree(baseline, work / 'baseline')
            for tree in trees.values():                # warm: bytecode, numba and other caches
                bringup_once(tree, domain, work)
            traces, firsts = [], {name: [] for name in trees}
            CPU.clear()                                # the measured runs only
            SECOND.clear()
            for i in range(runs):                      # interleaved: the same load for both
                trace = work / f'trace-{i}.txt'
                firsts['this tree'].append(bringup_once(REPO, domain, work, trace))
                traces.append(breakdown(trace))
                for name, tree in trees.items():
                    if tree != REPO:
                        firsts[name].append(bringup_once(tree, domain, work))
            exp, tries = {}, {}
            for _ in range(experiment_runs if experiment else 0):     # interleaved too
                for name, tree in trees.items():
                    for engine in ('graph', 'inprocess'):
                        tries.setdefault((name, engine), []).append(
                            experiment_times(tree, engine, domain, work))
            for key, got in tries.items():       # the run of median command wall
                exp[key] = sorted(got)[(len(got) - 1) // 2]
    finally:
        handle.close()
    rows = []
    for who, event, meaning in MILESTONES:
        vals = [t[(who, event)] for t in traces if (who, event) in t]
        cpus = [c for _, c in vals if c == c]
        rows.append([meaning, f'{_median([s for s, _ in vals]):.3f}' if vals else '-',
                     f'{_median(cpus):.3f}' if cpus and event != 'process-start' else '-'])
    body = ['Start-up of bringup on the smoke scenarios, recording, this tree: milestones '
            f'(ARTPLAN_STARTUP_TRACE), median of {runs} runs, seconds after the kernel '
            'created the bringup process, and the CPU seconds that process had used by '
            'then (all its threads; the last node\'s for the "last node" rows).', '',
            md_table(['milestone', 's', 'CPU s of the process'], rows), '']
    frows = [[name, f'{_median(v):.2f}', ', '.join(f'{x:.2f}' for x in v),
              f'{_median(SECOND.get(trees[name], [])):.2f}',
              f'{_median(CPU.get(trees[name], [])):.2f}',
              f'{os.getloadavg()[0]:.1f}' if name == 'this tree' else '']
             for name, v in firsts.items()]
    body += ['First episode: seconds from starting bringup to the first result row (from '
             'outside, interleaved runs), the same to the second row, and the CPU seconds '
             'of the whole run (bringup and its nodes; less moved by the load than the '
             'seconds):', '',
             md_table(['code', 'median s', 'runs', 'second episode: median s',
                       'median CPU s (run)', 'load at the end'], frows), '']
    mine = _median(firsts['this tree'])
    targets = [['first episode < 1.5 s after bringup starts (this tree)', f'{mine:.2f} s',
                verdict(mine < 1.5)]]
    if exp:
        erows = [[name, engine, f'{wall:.1f}', f'{own:.1f}', f'{cpu:.1f}']
                 for (name, engine), (wall, own, cpu) in exp.items()]
        body += [f'The default `artplan experiment` (seed 0), {experiment_runs} run(s) each '
                 '(the one of median wall shown): the wall of the '
                 "command as a user runs it, and the experiment's own time (results.json "
                 '`wall_time_s`, the three phases; not the imports, the initiation and the '
                 'output files), and the CPU seconds of the command and every process it '
                 'started (less moved by the load than the walls):', '',
                 md_table(['code', 'engine', 'command wall s', 'experiment s', 'CPU s'],
                          erows), '']
        g, i = exp[('this tree', 'graph')], exp[('this tree', 'inprocess')]
        targets += [['`artplan experiment --engine graph` <= 10 s (command wall; experiment)',
                     f'{g[0]:.1f} s; {g[1]:.1f} s', verdict(g[0] <= 10)],
                    ['`artplan experiment --engine inprocess` <= 1 s (command wall; experiment)',
                     f'{i[0]:.1f} s; {i[1]:.1f} s', verdict(i[0] <= 1)]]
    body += [md_table(['target', 'measured', 'verdict'], targets), '',
             'Machine: a shared 2-core VM, loaded by other work while this ran; the '
             'numbers move with that load.']
    report('Graph start-up (issue 16, point 3)', '\n'.join(body), 'bench.startup', write)
    return {'firsts': firsts, 'breakdown': rows, 'experiment': exp}


def merge_base() -> str:
    """Return the commit where this branch left main ('' when there is none)."""
    return subprocess.run(['git', 'merge-base', 'HEAD', 'main'], cwd=REPO,
                          capture_output=True, text=True).stdout.strip()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='bench.startup', description=__doc__.strip().split('\n')[0])
    ap.add_argument('--runs', type=int, default=3, help='bringup runs per tree (default 3)')
    ap.add_argument('--baseline', default='', help='git ref to compare with (default: the '
                    'merge base with main; "none" for this tree only)')
    ap.add_argument('--no-experiment', action='store_true',
                    help='skip the `artplan experiment` runs')
    ap.add_argument('--experiment-runs', type=int, default=1,
                    help='runs of each experiment command (default 1; the median is shown)')
    ap.add_argument('--no-write', action='store_true', help='do not append to BENCHMARKS.md')
    a = ap.parse_args(argv)
    ref = a.baseline or merge_base()
    run(max(1, a.runs), None if ref in ('', 'none') else ref, not a.no_experiment,
        not a.no_write, max(1, a.experiment_runs))
    return 0


if __name__ == '__main__':
    sys.exit(main())
