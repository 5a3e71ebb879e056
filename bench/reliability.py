# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Reliability targets of issue 14, measured with real processes, real files and real DDS.

    python -m bench.reliability [--saves 3] [--pairs 10] [--forgeries 5] [--kill-episodes 60]
                                [--no-write]

1. knowledge never lost silently: `artplan run --engine graph` with the knowledge
   file on a full tmpfs, on a read-only bind mount and locked by another process,
   `--saves` runs each: how many exit 0 without the run's knowledge in the file
   (target 0), how many print the one-line error;
2. `--pairs` pairs of graph runs started at once on one machine and one domain
   (different files and seeds): how many runs equal the in-process engine (target all);
3. forged and duplicate commits to a real recognizer: how many are accepted
   (target 0) and how many log lines each refusal gave (target exactly 1);
4. SIGKILL of each node kind mid-run under `bringup --respawn`: one result row per
   scenario and knowledge equal to an uninterrupted in-process run (target yes, each).

Mounting needs root; without it the disk-full and read-only rows say so. Appends a
section to BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import threading
import time

from bench.common import md_table, REPO, report, verdict

SMOKE = REPO / 'config' / 'scenarios' / 'smoke.yaml'
NODES = ('planner', 'world', 'vision', 'recognizer')


def _env(domain: int) -> dict:
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               RMW_IMPLEMENTATION='rmw_fastrtps_cpp', PYTHONUNBUFFERED='1')
    env.pop('ROS_STATIC_PEERS', None)
    return env


def _artplan(args, env=None, wait=True):
    p = subprocess.Popen(
        [sys.executable, '-m', 'artplan_ros', *args],
        env=env,
        cwd=REPO,
        text=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        stdin=subprocess.DEVNULL,
    )
    if not wait:
        return p
    out, err = p.communicate(timeout=900)
    return p.returncode, out, err


def _episodes_in(path: Path) -> int:
    from artplan_ros.core.persistence import KnowledgeFileError, load_state
    try:
        return int(load_state(path)['episodes'])
    except (KnowledgeFileError, OSError):
        return -1


def _mount(*args) -> str | None:
    r = subprocess.run(['mount', *args], capture_output=True, text=True)
    return None if r.returncode == 0 else (r.stderr.strip() or f'mount exit {r.returncode}')


def _fill(directory: Path) -> None:
    fd = os.open(directory / 'filler', os.O_WRONLY | os.O_CREAT, 0o644)
    try:
        while True:
            os.write(fd, b'\0' * 512)
    except OSError:
        pass
    finally:
        os.close(fd)


# ---------------------------------------------------------------------------
# 1. knowledge saves


def knowledge_cases(runs: int, domain: int, work: Path) -> list[list]:
    from artplan_ros.core.persistence import KnowledgeLock

    env = _env(domain)
    rows = []
    for case in ('disk full (tmpfs)', 'read-only bind mount', 'lock held by another process'):
        exit0_unsaved = with_line = 0
        why = ''
        for i in range(runs):
            d = work / f'save-{len(rows)}-{i}'
            d.mkdir(parents=True)
            src = d / 'src'
            src.mkdir()
            target = src
            mounts = []
            if case.startswith('disk'):
                why = _mount('-t', 'tmpfs', '-o', 'size=256k', 'tmpfs', str(src))
                if why:
                    break
                mounts.append(src)
            know = src / 'robot.knowledge.json'
            code, _, err = _artplan(['run', '--scenarios', str(SMOKE), '--engine', 'inprocess',
                                     '--knowledge', str(know), '--out', str(d / 'seed')])
            before = _episodes_in(know)
            lock = None
            if case.startswith('disk'):
                _fill(src)
            elif case.startswith('read-only'):
                target = d / 'ro'
                target.mkdir()
                why = _mount('--bind', str(src), str(target)) or _mount(
                    '-o', 'remount,bind,ro', str(target)
                )
                mounts.append(target)
                if why:
                    break
            else:
                lock = KnowledgeLock(know).acquire()
            try:
                k = target / know.name
                code, _, err = _artplan(['run', '--scenarios', str(SMOKE), '--engine', 'graph',
                                         '--knowledge', str(k), '--out', str(d / 'out')], env=env)
                saved = _episodes_in(k) == before + 4
                exit0_unsaved += code == 0 and not saved
                with_line += code == 1 and any(
                    line.startswith('artplan run: error: ')
                    and ('knowledge not saved: ' in line or 'is in use by' in line)
                    for line in err.splitlines()
                )
            finally:
                if lock is not None:
                    lock.release()
                for m in reversed(mounts):
                    subprocess.run(['umount', '-l', str(m)], capture_output=True)
        if why:
            rows.append([case, 0, '-', '-', f'not run: {why}'])
        else:
            rows.append([case, runs, exit0_unsaved, with_line, verdict(
                exit0_unsaved == 0 and with_line == runs)])
    return rows


# ---------------------------------------------------------------------------
# 2. simultaneous pairs


def _strip(path: Path):
    return [{k: v for k, v in e.items() if k != 'wall_time_s'}
            for e in json.loads(path.read_text())['episodes']]


def pairs(n: int, domain: int, work: Path) -> tuple[int, int, float]:
    from artplan_ros.core.scenarios import dump_scenarios, load_scenarios

    env = _env(domain)
    other = work / 'reversed.yaml'
    other.write_text(dump_scenarios(list(reversed(load_scenarios(SMOKE)))), encoding='utf-8')
    files = {'a': SMOKE, 'b': other}
    refs = {}
    for name, f in files.items():
        for seed in range(n):
            out = work / f'ref-{name}-{seed}'
            code, _, err = _artplan(
                [
                    'run',
                    '--scenarios',
                    str(f),
                    '--engine',
                    'inprocess',
                    '--seed',
                    str(seed + 100),
                    '--out',
                    str(out),
                ]
            )
            refs[(name, seed)] = _strip(out / 'results.json')
    equal = 0
    t0 = time.monotonic()
    for seed in range(n):
        procs = {
            name: _artplan(
                [
                    'run',
                    '--scenarios',
                    str(f),
                    '--engine',
                    'graph',
                    '--seed',
                    str(seed + 100),
                    '--out',
                    str(work / f'pair{seed}-{name}'),
                ],
                env=env,
                wait=False,
            )
            for name, f in files.items()
        }
        for name, p in procs.items():
            p.communicate(timeout=900)
            res = work / f'pair{seed}-{name}' / 'results.json'
            equal += p.returncode == 0 and res.exists() and _strip(res) == refs[(name, seed)]
    return equal, 2 * n, time.monotonic() - t0


# ---------------------------------------------------------------------------
# 3. forged and duplicate commits


def forgeries(repeats: int, domain: int, work: Path) -> dict:
    """
    Count forged and duplicate commits.

    Forged commits of this run (each must be refused and logged once), of another run
    (refused, one throttled line), duplicates of an honest commit (first answer, not counted).
    """
    from artplan_msgs.srv import Classify, CommitEpisode
    from artplan_ros.convert import grid_to_occupancy
    from artplan_ros.core.generator import generate_smoke_set
    from artplan_ros.core.vision import VisionSensor
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    env = _env(domain)
    know = work / 'forge.knowledge.json'
    log = work / 'forge-recognizer.log'
    run = 'run_bench_forge'
    with open(log, 'wb') as fh:
        node = subprocess.Popen(
            [
                sys.executable,
                '-m',
                'artplan_ros.nodes.recognizer',
                '--ros-args',
                '-p',
                f'knowledge_file:={know}',
                '-p',
                f'run_id:={run}',
            ],
            env=env,
            cwd=REPO,
            stdout=fh,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
        )
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    probe = rclpy.create_node('forger', context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(probe)
    cls_cli = probe.create_client(Classify, 'classify')
    com_cli = probe.create_client(CommitEpisode, 'commit_episode')

    def call(cli, req):
        if not cli.wait_for_service(timeout_sec=120):
            raise RuntimeError('recognizer not available')
        fut = cli.call_async(req)
        ex.spin_until_future_complete(fut, timeout_sec=60)
        return fut.result()

    def logged(after: int, needle: str) -> int:
        deadline = time.monotonic() + 2.0
        while True:             # the node's log line may lag its answer a little
            n = log.read_text(errors='replace')[after:].count(needle)
            if n or time.monotonic() > deadline:
                return n
            time.sleep(0.02)

    c = {'same': 0, 'same_accepted': 0, 'same_once': 0, 'other': 0,
         'other_accepted': 0, 'dup': 0, 'dup_not_first': 0}
    try:
        smoke = generate_smoke_set()
        for ep in range(repeats):
            sc = smoke[ep % len(smoke)]
            view = grid_to_occupancy(VisionSensor().structure_view(sc.grid, sc.start))
            (r0, c0), (r1, c1) = sc.start, sc.goal
            man = abs(r0 - r1) + abs(c0 - c1)
            r = call(
                cls_cli,
                Classify.Request(
                    episode=ep,
                    robot='honest',
                    view=view,
                    learn=True,
                    run_id=run,
                    phase='run',
                    start_row=r0,
                    start_col=c0,
                    goal_row=r1,
                    goal_col=c1,
                ),
            )
            base = {
                'episode': ep,
                'robot': 'honest',
                'class_id': r.recognition.class_id,
                'has_plan': False,
                'path_length': man,
                'reached_goal': True,
                'run_id': run,
                'phase': 'run',
                'ticket': r.ticket,
            }
            forged = [
                {'class_id': -1, 'ticket': 0},
                {'ticket': r.ticket ^ 0x77},
                {'path_length': max(man - 1, 0)},
                {'class_id': r.recognition.class_id + 1},
                {'episode': ep + 1000},
                {'phase': 'test'},
                {'robot': 'thief'},
            ]
            for kw in forged:
                mark = len(log.read_text(errors='replace'))
                resp = call(com_cli, CommitEpisode.Request(**{**base, **kw}))
                c['same'] += 1
                c['same_accepted'] += bool(resp.ok)
                c['same_once'] += logged(mark, 'rejected commit_episode') == 1
            resp = call(com_cli, CommitEpisode.Request(**{**base, 'run_id': 'run_other'}))
            c['other'] += 1
            c['other_accepted'] += bool(resp.ok)
            ok = call(com_cli, CommitEpisode.Request(**base))
            assert ok.ok, ok.error
            for _ in range(2):
                d = call(com_cli, CommitEpisode.Request(**base))
                c['dup'] += 1
                c['dup_not_first'] += not (d.ok and d.duplicate and d.knowledge_level ==
                                           ok.knowledge_level)
        time.sleep(0.5)
        text = log.read_text(errors='replace')
        c['other_lines'] = text.count("dropped commit_episode of run 'run_other'")
        c['dup_lines'] = text.count("duplicate commit of robot 'honest'")
        # episodes beyond the honest ones
        c['counted_extra'] = _episodes_in(know) - repeats
    finally:
        ex.shutdown(timeout_sec=1.0)
        probe.destroy_node()
        ctx.try_shutdown()
        node.send_signal(signal.SIGTERM)
        node.wait(30)
    return c


# ---------------------------------------------------------------------------
# 4. SIGKILL each node kind


def _pid(module: str, marker: str) -> int | None:
    for entry in os.listdir('/proc'):
        if entry.isdigit():
            try:
                argv = Path(
                    f'/proc/{entry}/cmdline').read_bytes().decode(errors='replace').split('\0')
            except OSError:
                continue
            if f'artplan_ros.nodes.{module}' in argv and any(marker in a for a in argv):
                return int(entry)
    return None


def kills(episodes: int, domain: int, work: Path) -> list[list]:
    from artplan_ros.core.generator import generate_training_set
    from artplan_ros.core.persistence import first_difference, load_state
    from artplan_ros.core.scenarios import dump_scenarios
    from artplan_ros.experiment import make_engine, run_file
    from artplan_ros.graph import run_graph

    scen = work / 'kill.yaml'
    scen.write_text(dump_scenarios(generate_training_set()[:episodes]), encoding='utf-8')
    ref_know = work / 'kill-ref.knowledge.json'
    run_file(scen, make_engine('inprocess'), seed=3, out_dir=work / 'kill-ref', knowledge=ref_know)
    ref = load_state(ref_know)
    rows = []
    for victim in NODES:
        out, know = work / f'kill-{victim}', work / f'kill-{victim}.knowledge.json'
        box: dict = {}

        def go():
            try:
                box['r'] = run_graph(
                    scen,
                    seed=3,
                    out_dir=out,
                    knowledge=know,
                    env=_env(domain),
                    respawn=victim,
                    timeout=900,
                    params={
                        'planner': {'service_timeout': 2.0, 'step_timeout': 1.0, 'max_retries': 60}
                    },
                )
            except Exception as exc:  # noqa: BLE001
                box['e'] = exc
        t = threading.Thread(target=go)
        t0 = time.monotonic()
        t.start()
        res = out / 'graph-results.jsonl'
        while t.is_alive() and (not res.exists() or res.read_text().count('\n') < episodes // 6):
            time.sleep(0.02)
        at = res.read_text().count('\n') if res.exists() else 0
        pid = _pid(victim, str(out.resolve()))
        if pid is not None:
            os.kill(pid, signal.SIGKILL)
        t.join(900)
        lines = [json.loads(x)['index'] for x in res.read_text().splitlines()
                 if x.strip()] if res.exists() else []
        got = load_state(know) if know.exists() else {}
        same = 'e' not in box and first_difference(
            {k: v for k, v in got.items() if k != 'runs'}, ref) is None
        one_each = lines == list(range(episodes))
        rows.append(
            [
                victim,
                f'after {at} of {episodes}' if pid else 'not found',
                len(lines),
                'yes' if one_each else 'NO',
                'yes' if same else 'NO',
                f'{time.monotonic() - t0:.0f}',
                verdict(one_each and same and pid is not None),
            ]
        )
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog='python -m bench.reliability',
                                 description=__doc__.strip().split('\n\n')[0])
    ap.add_argument('--saves', type=int, default=3, help='runs per knowledge-save case')
    ap.add_argument('--pairs', type=int, default=10, help='pairs of simultaneous graph runs')
    ap.add_argument('--forgeries', type=int, default=5,
                    help='rounds of 8 forged + 2 duplicate commits')
    ap.add_argument('--kill-episodes', type=int, default=60, help='scenarios of each SIGKILL run')
    ap.add_argument('--no-write', action='store_true',
                    help='print only, do not append to BENCHMARKS.md')
    args = ap.parse_args(argv)

    from artplan_ros.domains import allocate_domain_id

    domain, handle = allocate_domain_id()
    parts = []
    t_all = time.monotonic()
    try:
        with tempfile.TemporaryDirectory(prefix='artplan-rel-') as tmp:
            work = Path(tmp)
            rows = knowledge_cases(args.saves, domain, work)
            parts.append(
                '### Knowledge saves (smoke set, 4 episodes, graph engine)\n\n'
                + md_table(
                    [
                        'case',
                        'runs N',
                        'exit 0 without the knowledge saved (target 0)',
                        'exit 1 with the one-line error',
                        'verdict',
                    ],
                    rows,
                )
            )
            eq, total, wall = pairs(args.pairs, domain, work)
            parts.append(
                f'### {args.pairs} pairs of simultaneous graph runs, one machine, one '
                f'domain\n\n'
                + md_table(
                    ['runs', 'equal to the in-process engine', 'wall s', 'verdict'],
                    [[total, eq, wall, verdict(eq == total)]],
                )
            )
            f = forgeries(args.forgeries, domain, work)
            ok = (
                f['same_accepted'] == f['other_accepted'] == 0
                and f['same_once'] == f['same']
                and f['dup_not_first'] == 0
                and f['counted_extra'] == 0
                and f['dup_lines'] == f['dup']
            )
            parts.append('### Forged and duplicate commits to one recognizer\n\n' + md_table(
                ['requests', 'sent', 'accepted (target 0)', 'log lines', 'note'],
                [['forged, this run (7 kinds: no/invented ticket, short path, other class, '
                  'episode, '
                  'phase, robot)', f['same'], f['same_accepted'],
                  f"{f['same_once']} of {f['same']} logged exactly once", ''],
                 ['of another run', f['other'], f['other_accepted'], f['other_lines'],
                  'dropped with one throttled line per 5 s'],
                 ['duplicates of an honest commit', f['dup'], f"{f['dup'] - f['dup_not_first']} "
                                                              f'got the first '
                  'answer', f"{f['dup_lines']} (one each)",
                  f"{f['counted_extra']} counted again (target 0)"]])
                + f'\n\nVerdict: {verdict(ok)}.')
            rows = kills(args.kill_episodes, domain, work)
            parts.append(
                '### SIGKILL of each node kind mid-run, bringup --respawn\n\n'
                + md_table(
                    [
                        'killed node',
                        'killed',
                        'result rows',
                        'one row per scenario',
                        'knowledge = uninterrupted',
                        'wall s',
                        'verdict',
                    ],
                    rows,
                )
            )
    finally:
        handle.close()
    body = '\n\n'.join(parts) + (
        f'\n\nTotal {time.monotonic() - t_all:.0f} s on a 2-core Debian 12 VM, shared/loaded '
        f'(other agents '
        f'running); counts are modest to fit it (N = {args.saves} runs per save case, '
        f'{args.pairs} pairs, '
        f'{args.forgeries} rounds of forgeries, {args.kill_episodes} scenarios per kill).\n')
    report('Reliability: knowledge saves, isolated runs, forged commits, respawned nodes', body,
           'bench.reliability', write=not args.no_write)
    return 0


if __name__ == '__main__':
    sys.exit(main())
