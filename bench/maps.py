# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Maps: per-step cost over map size, in process and over the graph, and the live view's share.

Maps: per-step cost over map size (20x20 inline scenarios, 96x96 and 384x384 nav2 map files)
in-process and over the graph, and the live view's (Foxglove server) share of a graph run.

Per-step cost: the wall time of a scenario file's episodes divided by their moves
(in-process: engine.run_scenarios; graph: the planner's own "steps" seconds and
moves, from its log line, so process start-up is not counted). The map files are
core.generator.walls_map worlds written with core.mapfile.write_map_file; each
has two scenarios (corner to corner, headings east and south). Live overhead:
the same graph run with and without `--live` (the live node with a connected
Foxglove-protocol client subscribed to every channel), alternating, best of
`--live-runs` (5; quick 2) and in medians, on the random set (quick, 20 episodes)
or the training set (134 episodes), with the CPU seconds of the graph's processes
beside the walls (on a loaded machine the walls move with the load, the CPU much
less), and a third kind in the same alternation: the live node as a process of its
own (`--live-process`, the layout before it was composed into the world's process;
`--no-process` skips it). Run ``python -m bench.maps [--quick] [--live-runs N]``.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
from pathlib import Path
import re
import socket
import tempfile
import threading
import time

from bench.common import cores, interleaved_best, md_table, REPO, report, verdict

SMOKE = REPO / 'config' / 'scenarios' / 'smoke.yaml'


def map_scenarios(folder: Path, side: int, res: float = 0.05) -> Path:
    """Return a scenario file of two corner-to-corner episodes on a walls_map of `side` cells."""
    from artplan_ros.core.generator import walls_map
    from artplan_ros.core.mapfile import write_map_file

    write_map_file(folder, f'map{side}', walls_map(side, seed=5), res, (0.0, 0.0))

    def xy(row, col):
        return [(col + 0.5) * res, (side - 1 - row + 0.5) * res]
    sw, se, ne = xy(side - 2, 1), xy(side - 2, side - 2), xy(1, side - 2)
    f = folder / f'scen{side}.yaml'
    f.write_text('scenarios:\n'
                 f'- name: east\n  map_file: map{side}.yaml\n  start: {sw}\n  goal: {se}\n'
                 f'- name: south\n  map_file: map{side}.yaml\n  start: {ne}\n  goal: {sw}\n')
    return f


def inprocess_cost(path: Path, seed: int = 4) -> tuple[float, float, int, int]:
    """
    Return the in-process cost per move and per episode on a map file.

    (seconds per move of the lock-step loop, seconds per episode outside it, moves, episodes
    reaching the goal): engine.run_episode's calls in its order, the step loop timed on its own
    (outside it: recall, begin, finish, commit and the BFS yardstick over the whole map).
    """
    from artplan_ros.core.experience import Experience
    from artplan_ros.core.planner import Planner
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.core.shortest import shortest_path_length
    from artplan_ros.core.vision import VisionSensor
    from artplan_ros.core.workspace import WorkSpace
    from artplan_ros.experiment import core_params

    p = core_params()                   # the nodes' declared defaults, as the graph runs
    planner = Planner(seed, **p.get('planner', {}))
    experience, vision = Experience(**p.get('recognizer', {})), VisionSensor(**p.get('vision', {}))
    loop = other = 0.0
    moves = reached = 0
    for sc in load_scenarios(path):
        t0 = time.perf_counter()
        world = WorkSpace(sc)
        view = vision.structure_view(sc.grid, sc.start)
        recognition, plan = experience.recall(view)
        planner.begin_episode(sc.start, sc.goal, recognition, plan,
                              view=view, view_robot=vision.robot_cell)
        reading = vision.sense(sc.grid, sc.start)
        t1 = time.perf_counter()
        while (move := planner.decide(reading)) is not None:
            outcome = world.apply(move)
            planner.observe(outcome)
            reading = vision.sense(sc.grid, outcome.position)
            moves += 1
        t2 = time.perf_counter()
        summary, new_plan = planner.finish()
        experience.commit(recognition.class_id, new_plan,
                          summary.path_length, summary.reached_goal)
        shortest_path_length(sc.grid, sc.start, sc.goal)
        reached += summary.reached_goal
        loop += t2 - t1
        other += (t1 - t0) + (time.perf_counter() - t2)
    n = len(load_scenarios(path))
    return loop / max(moves, 1), other / n, moves, reached


_STEPS = re.compile(r'finished \d+ episodes, (\d+) moves; .* steps ([0-9.]+) \(')


def graph_run(path: Path, out: Path, live_port: int | None = None, watch: bool = False,
              live_process: bool = False):
    """
    Run the graph once on a map file, optionally with the live view watched.

    One graph run: (wall seconds, seconds per move from the planner's log, moves, frames seen
    by the Foxglove client (watch), the live node's CPU seconds (its log), the CPU seconds of
    bringup and every node, the Foxglove client's CPU seconds (its thread)).
    """
    from bench.startup import _children_cpu
    from artplan_ros.domains import allocate_domain_id
    from artplan_ros.graph import run_graph

    domain, handle = allocate_domain_id()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    frames = {'n': 0, 'cpu': 0.0}
    stop = threading.Event()
    watcher = None
    if live_port is not None and watch:
        watcher = threading.Thread(target=_watch, args=(live_port, frames, stop), daemon=True)
        watcher.start()
    try:
        t0, cpu0 = time.perf_counter(), _children_cpu()
        run_graph(path, seed=4, out_dir=out, env=env, timeout=600, live_port=live_port,
                  live_process=live_process)
        wall, graph_cpu = time.perf_counter() - t0, _children_cpu() - cpu0
    finally:
        stop.set()
        handle.close()
        if watcher is not None:
            watcher.join(5)
    m = _STEPS.search((out / 'logs' / 'planner.log').read_text())
    moves, steps_s = (int(m.group(1)), float(m.group(2))) if m else (0, 0.0)
    cpu = 0.0
    if live_port is not None:
        log = out / 'logs' / ('live.log' if live_process else 'world.log')
        c = re.search(r'; CPU ([0-9.]+) s', log.read_text())
        cpu = float(c.group(1)) if c else float('nan')
    return wall, steps_s / max(moves, 1), moves, frames['n'], cpu, graph_cpu, frames['cpu']


def _watch(port: int, frames: dict, stop: threading.Event) -> None:
    """
    Watch as a Foxglove-protocol client: subscribe to every channel, count message frames.

    Once `stop` is set it reads on until the connection closes or is quiet for 0.2 s: on a
    loaded machine this client lags, and frames still queued at the end of the run count.
    """
    import websockets

    async def run():
        while not stop.is_set():
            try:
                async with websockets.connect(
                    f'ws://127.0.0.1:{port}', subprotocols=['foxglove.sdk.v1'], open_timeout=1
                ) as ws:
                    sid = 0
                    while True:     # after the run, on until what is queued has been read
                        try:
                            frame = await asyncio.wait_for(ws.recv(), 0.2)
                        except asyncio.TimeoutError:
                            if stop.is_set():
                                break
                            continue
                        if isinstance(frame, str):
                            msg = json.loads(frame)
                            if msg.get('op') == 'advertise':
                                subs = []
                                for ch in msg['channels']:
                                    sid += 1
                                    subs.append({'id': sid, 'channelId': ch['id']})
                                await ws.send(
                                    json.dumps({'op': 'subscribe', 'subscriptions': subs})
                                )
                        elif frame[:1] == b'\x01':
                            frames['n'] += 1
            except (
                OSError,
                asyncio.TimeoutError,
                Exception,
            ):  # noqa: BLE001 - server not up yet / gone
                await asyncio.sleep(0.1)
    asyncio.run(run())
    frames['cpu'] = time.thread_time()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    ap.add_argument('--quick', action='store_true', help='one graph run per size, 2 live pairs')
    ap.add_argument('--live-runs', type=int, default=None,
                    help='alternating runs of each kind for the live overhead (default 5, '
                         'quick 2)')
    ap.add_argument('--no-process', action='store_true',
                    help='skip the third kind of live runs (the live node as its own process)')
    ap.add_argument('--no-write', action='store_true',
                    help='print only, do not append to BENCHMARKS.md')
    args = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix='bench-maps-'))
    files = {'20x20 (smoke.yaml, inline)': SMOKE,
             '96x96 (map file)': map_scenarios(tmp, 96),
             '384x384 (map file)': map_scenarios(tmp, 384)}
    from artplan_ros.core.scenarios import load_scenarios

    rows = []
    costs = {}
    inprocess_cost(SMOKE)               # warm-up: imports, first ART calls
    for label, path in files.items():
        ip, ep, moves, reached = min((inprocess_cost(path) for _ in range(3)), key=lambda r: r[0])
        _wall, gp, gmoves, *_ = graph_run(path, tmp / f'g-{len(rows)}')
        costs[label] = (ip, gp)
        n_eps = len(load_scenarios(path))
        rows.append(
            [
                label,
                n_eps,
                moves,
                f'{reached}/{n_eps}',
                f'{ip * 1e6:.0f}',
                f'{ep * 1e3:.1f}',
                f'{gp * 1e6:.0f}',
                gmoves,
            ]
        )
    base_ip, base_gp = costs[next(iter(costs))]
    for row, (ip, gp) in zip(rows, costs.values()):
        row += [f'{ip / base_ip:.2f}', f'{gp / base_gp:.2f}']
    body = md_table(
        [
            'work space',
            'episodes',
            'moves',
            'reached',
            'us/move in-process (step ' 'loop)',
            'ms/episode outside the loop',
            "us/move graph (planner's step loop)",
            'moves (graph)',
            'in-process vs 20x20',
            'graph vs 20x20',
        ],
        rows,
    )
    body += ("\n\nIn-process: best of 3; 'outside the loop' is recall, begin, finish, commit and "
             'the '
             'BFS shortest-path yardstick over the whole map (the part that grows with the map; '
             'compiled, in scipy). '
             "Graph: one run each, the planner's own step-loop seconds over its moves (the ring's "
             'transport dominates it). The sensor, the move and the structure view cost O(range), '
             'not '
             "O(map); what the step loop costs beyond them is the planner's decide (its look-ups "
             'of remembered obstacles toward the goal row bisect per-column sorted rows).')

    repeats = args.live_runs or (2 if args.quick else 5)
    live_file = REPO / 'config' / 'scenarios' / ('random.yaml' if args.quick else 'training.yaml')
    path = live_file
    port = _free_port()
    runs = {'plain': [], 'live': [], 'process': []}
    loads = {'plain': [], 'live': [], 'process': []}

    def kind(name, **kw):
        def run():
            loads[name].append(os.getloadavg()[0])
            r = graph_run(path, tmp / f'{name}-{len(runs[name])}', **kw)
            runs[name].append(r)
            return r
        return name, run
    kinds = [kind('plain'), kind('live', live_port=port, watch=True)]
    if not args.no_process:
        kinds.append(kind('process', live_port=port, watch=True, live_process=True))
    best = interleaved_best(kinds, repeats)
    wp, wl = best['plain'][0], best['live'][0]
    frames = best['live'][1][3]
    ratio = wl / wp
    import statistics
    med_p = statistics.median(r[0] for r in runs['plain'])
    med_l = statistics.median(r[0] for r in runs['live'])
    cpu = statistics.median(r[4] for r in runs['live'])
    gcpu_p = statistics.median(r[5] for r in runs['plain'])
    gcpu_l = statistics.median(r[5] for r in runs['live'])
    view_cpu = statistics.median(r[6] for r in runs['live'])
    body += (
        f'\n\nLive view overhead ({live_file.name}, {len(load_scenarios(live_file))} '
        f'episodes; the '
        "graph run's wall time including start-up, "
        f'best of {repeats}, alternating): without `--live` {wp:.2f} s, with `--live` and a '
        f'Foxglove-protocol client subscribed to every channel ({frames} message frames '
        f'received) '
        f'{wl:.2f} s: x{ratio:.3f} (target <= 1.10: {verdict(ratio <= 1.10)}); medians '
        f'{med_p:.2f} s and '
        f'{med_l:.2f} s: x{med_l / med_p:.3f} ({verdict(med_l / med_p <= 1.10)}). CPU seconds of '
        'bringup and every node (median, load-independent where the walls are not): plain '
        f'{gcpu_p:.2f} s, live {gcpu_l:.2f} s: x{gcpu_l / gcpu_p:.3f}; the Foxglove client in '
        f'this process (its thread, median) {view_cpu:.2f} s more. Every run: plain '
        + ', '.join(f'{r[0]:.2f}' for r in runs['plain'])
        + ' s; live '
        + ', '.join(f'{r[0]:.2f}' for r in runs['live'])
        + " s. The live node's own CPU time "
        f'(median, start-up included): {cpu:.2f} s, {100 * cpu / (med_l * cores()):.1f} % of '
        f'the {cores()} cores '
        'over the live run.'
        + (
            " The two kinds' ranges overlap on this machine."
            if max(r[0] for r in runs['plain']) >= min(r[0] for r in runs['live'])
            else ''
        )
        + (" `--live` composes the live node into the world's process (bringup); its CPU "
           "above is its share of the world's thread (imports, construction, callbacks, "
           'flushes), not counting the DDS and WebSocket threads.')
        + ' Load average (1 min) at the start of each run: plain '
        + ', '.join(f'{x:.1f}' for x in loads['plain']) + '; live '
        + ', '.join(f'{x:.1f}' for x in loads['live']) + '.'
    )
    if runs['process']:
        pr = runs['process']
        wq = best['process'][0]
        med_q = statistics.median(r[0] for r in pr)
        gcpu_q = statistics.median(r[5] for r in pr)
        body += (
            '\n\nSide by side in the same alternation, the live node as a process of its own '
            '(`bringup --live --live-process`, the layout before composition; '
            f'{best["process"][1][3]} message frames): best {wq:.2f} s: x{wq / wp:.3f} of plain, '
            f'median {med_q:.2f} s: x{med_q / med_p:.3f}; CPU of bringup and every node '
            f'{gcpu_q:.2f} s: x{gcpu_q / gcpu_p:.3f}; its own CPU (median, its process) '
            f'{statistics.median(r[4] for r in pr):.2f} s. Every run: '
            + ', '.join(f'{r[0]:.2f}' for r in pr) + ' s; load '
            + ', '.join(f'{x:.1f}' for x in loads['process']) + '.'
        )
    report('Maps: per-step cost over map size, live view overhead', body, 'bench.maps',
           write=not args.no_write)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
