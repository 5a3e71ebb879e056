# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Graph speed: the node graph against a bare rclpy relay ring.

Graph speed: lock-step steps/s and per-step latency through the node graph vs a bare
three-process rclpy relay ring of the same messages (the transport ceiling), in one run.

The ring is planner -> ``move`` (artplan_msgs/Move) -> world -> ``move_result``
(MoveResult) -> vision -> ``sensor_flags`` (SensorFlags) -> planner: the graph's
topics, message types and QoS, with nothing but relaying in the three
processes, spun three ways: rclpy's SingleThreadedExecutor, the EventsExecutor
the nodes use, and a lean rcl wait loop on rclpy's private binding (the
ceiling; only this benchmark keeps it). The same passive probe (a subscriber
in this process) timestamps every ``sensor_flags`` message in all, so all are
measured the same way: a step is the interval between consecutive flags of
one episode. Rings and graph runs alternate; the best run of each counts. Also
the wall time of the default ``artplan experiment`` with each engine. With
``--baseline DIR`` (another checkout, e.g. ``git archive`` of the commit before a
change) its graph runs alternate with this tree's in the same run, for a
before/after side by side. Run ``python -m bench.graph_speed [--quick]``.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time

from bench.common import md_table, REPO, report, verdict


class LeanLoop:
    """
    The lean ring's wait loop: one rcl wait per message, straight on rclpy's private binding.

    Measured ceiling only (what the nodes used before issue 17): it builds
    `_rclpy.WaitSet` itself and calls `take_message`, private rclpy API that
    the package no longer uses (the nodes spin common.make_executor's EventsExecutor).

    rclpy's SingleThreadedExecutor.spin_once costs several hundred microseconds
    of Python per callback (it rebuilds the wait set through context managers,
    wraps every callback in a Task, and so on), paid three times per step. This
    loop waits on one wait set that holds every subscription, service, client
    and timer of the node; a message on a `hot` subscription (the ring topic the
    node answers) is taken and handed to its callback directly, anything else
    ready (services, latched topics, client answers, timers) is left to the
    executor (`spin_once(timeout_sec=0)`), so every other behaviour is rclpy's own.
    """

    def __init__(self, node, executor, hot: list) -> None:
        self.node, self.executor = node, executor
        self.hot = list(hot)
        self._hot_ptrs = {sub.handle.pointer for sub in self.hot}
        self._ws = None
        self._sizes = None

    def _wait_set(self, subs, clis, srvs, tmrs):
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
        sizes = (len(subs), len(clis), len(srvs), len(tmrs))
        if self._ws is None or sizes != self._sizes:
            self._ws = _rclpy.WaitSet(sizes[0], 0, sizes[3], sizes[1], sizes[2], 0,
                                      self.node.context.handle)
            self._sizes = sizes
        return self._ws

    def wait(self, timeout_sec: float) -> bool:
        """Wait once, at most `timeout_sec`; True when a hot message was handled."""
        node = self.node
        subs, clis, srvs, tmrs = (list(node.subscriptions), list(node.clients),
                                  list(node.services), list(node.timers))
        ws = self._wait_set(subs, clis, srvs, tmrs)
        ws.clear_entities()
        for e in subs:
            ws.add_subscription(e.handle)
        for e in clis:
            ws.add_client(e.handle)
        for e in srvs:
            ws.add_service(e.handle)
        for e in tmrs:
            ws.add_timer(e.handle)
        ws.wait(int(timeout_sec * 1e9))
        ready = ws.get_ready_entities('subscription')
        handled = False
        cold = bool(ws.get_ready_entities('service') or ws.get_ready_entities('client')
                    or ws.get_ready_entities('timer'))
        for sub in self.hot:
            if sub.handle.pointer in ready:
                taken = sub.handle.take_message(sub.msg_type, sub.raw)
                if taken is not None:
                    sub.callback(taken[0])
                    handled = True
        if not cold:
            hot_ptrs = self._hot_ptrs
            cold = any(p not in hot_ptrs for p in ready)
        if cold or not (ready or handled):     # idle timeout: let rclpy see its waitables too
            self.executor.spin_once(timeout_sec=0)
        return handled


def allocate_domain() -> tuple[int, object]:
    """Return a ROS_DOMAIN_ID no test or benchmark holds (same flock files as the test suite)."""
    from artplan_ros.domains import allocate_domain_id
    return allocate_domain_id()


# --- the bare ring -----------------------------------------------------------------------
RING_MODES = ('executor', 'events', 'lean')


def ring_node(role: str, steps: int, warmup: int, mode: str = 'executor') -> int:
    """
    One process of the ring. role: planner (drives and times), world or vision (relay).

    `mode`: executor = rclpy's SingleThreadedExecutor; events = the nodes'
    runtime (common.make_executor: rclpy.experimental.EventsExecutor, public
    API); lean = a direct rcl wait loop (LeanLoop, private rclpy API): the
    transport ceiling without executor overhead.
    """
    from artplan_msgs.msg import Move, MoveResult, SensorFlags
    from artplan_ros.nodes.common import make_executor, QOS_STEP
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    rclpy.init()
    node = rclpy.create_node(f'ring_{role}')
    ex = make_executor() if mode == 'events' else SingleThreadedExecutor()
    ex.add_node(node)
    if role == 'world':
        pub = node.create_publisher(MoveResult, 'move_result', QOS_STEP)
        out = MoveResult()
        out.header.frame_id = 'map'

        def on_move(m):
            out.episode, out.step, out.direction = m.episode, m.step, m.direction
            out.requested = out.moved = m.distance
            out.row, out.col = 10, 10
            pub.publish(out)
        hot = node.create_subscription(Move, 'move', on_move, QOS_STEP)
    elif role == 'vision':
        pub = node.create_publisher(SensorFlags, 'sensor_flags', QOS_STEP)
        out = SensorFlags()
        out.header.frame_id = 'map'
        out.near_range, out.far_range = 1, 4
        probed = []         # set once the probe is matched: no step flows past it unseen

        def on_result(m):
            if not probed:
                return
            out.episode, out.step, out.row, out.col = m.episode, m.step, m.row, m.col
            out.free_front = out.free_left = out.free_right = out.free_back = 3
            pub.publish(out)
        hot = node.create_subscription(MoveResult, 'move_result', on_result, QOS_STEP)
    else:
        pub = node.create_publisher(Move, 'move', QOS_STEP)
        got = {'step': -1}
        hot = node.create_subscription(SensorFlags, 'sensor_flags',
                                       lambda m: got.__setitem__('step', m.step), QOS_STEP)
    if mode == 'lean':
        loop = LeanLoop(node, ex, hot=[hot])
        spin_once = loop.wait
    else:
        def spin_once(timeout_sec):
            ex.spin_once(timeout_sec=timeout_sec)
    if role == 'vision':        # the probe (bench process) must be matched before the steps flow
        deadline = time.monotonic() + 30
        while pub.get_subscription_count() < 2 and time.monotonic() < deadline:
            spin_once(0.05)
        probed.append(True)
    if role != 'planner':
        signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt))
        try:
            while True:
                spin_once(1.0)
        except (KeyboardInterrupt, Exception):  # noqa: BLE001 - shutdown
            pass
        return 0

    deadline = time.monotonic() + 60
    while not (pub.get_subscription_count() > 0) and time.monotonic() < deadline:
        spin_once(0.05)
    msg = Move()
    msg.header.frame_id = 'map'
    msg.distance = 1
    rtts = []
    step = 0
    ok_in_row = 0
    while ok_in_row < warmup and time.monotonic() < deadline:   # discovery of the whole ring
        step += 1
        msg.step = step
        pub.publish(msg)
        t_end = time.monotonic() + 0.5
        while got['step'] != step and time.monotonic() < t_end:
            spin_once(0.05)
        ok_in_row = ok_in_row + 1 if got['step'] == step else 0
    msg.episode = 1
    for _ in range(steps):
        step += 1
        msg.step = step
        t0 = time.perf_counter()
        pub.publish(msg)
        while got['step'] != step:
            spin_once(1.0)
        rtts.append(time.perf_counter() - t0)
    print(json.dumps({'rtts': rtts}), flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0


#: the namespace of the benchmark's graph runs (a run's own is random; the probe must know it)
GRAPH_NS = '/bench_graph'


class Probe:
    """
    Passive sensor_flags subscriber in this process: (time, episode, step) of every message.

    It listens on the rings' `/sensor_flags` and on the graph's `GRAPH_NS/sensor_flags`
    (graph runs live in a namespace of their own, graph.run_graph). Before a graph run
    (`arm`) it stands in for the recorder: it announces `recorder_ready` once it sees the
    graph's vision, and the planner (wait_for_recorder) starts only then, as a ring's
    vision waits for the probe; else a probe matched late on a loaded machine missed a
    run's first episodes or the whole run.
    """

    def __init__(self, domain: int):
        from artplan_msgs.msg import SensorFlags
        from artplan_ros.nodes.common import QOS_STEP, READY_GRACE
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import HistoryPolicy, QoSProfile
        from std_msgs.msg import Empty

        self._empty, self._grace = Empty, READY_GRACE.default
        self._ready_pub = None
        self._armed_at: float | None = None
        self._armed = False

        self.ctx = Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node('bench_probe', context=self.ctx)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.stamps: list[tuple[float, int, int]] = []
        # a deep queue: a probe that falls behind on a loaded machine takes the queued flags
        # later but loses none (with the rings' depth 10 it lost the oldest, and the intervals
        # left were the short ones of the burst it took: the fastest ring was overrated)
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100_000,
                         reliability=QOS_STEP.reliability, durability=QOS_STEP.durability)
        self.subs = [self.node.create_subscription(SensorFlags, topic, self._record, qos)
                     for topic in ('/sensor_flags', f'{GRAPH_NS}/sensor_flags')]
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self):
        """
        Take each message straight from an rcl wait set.

        Each message is taken straight from an rcl wait set (no executor), so the probe keeps up
        with a graph faster than rclpy's executor; the same for the ring and the graph.
        """
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
        ws = _rclpy.WaitSet(len(self.subs), 0, 0, 0, 0, 0, self.ctx.handle)
        while not self.stop.is_set():
            ws.clear_entities()
            for sub in self.subs:
                ws.add_subscription(sub.handle)
            ws.wait(50_000_000)
            ready = ws.get_ready_entities('subscription')
            for sub in self.subs:
                if sub.handle.pointer in ready:
                    taken = sub.handle.take_message(sub.msg_type, sub.raw)
                    if taken is not None:
                        self._record(*taken)
            if self._armed:
                self._announce()

    def _record(self, msg, info=None) -> None:
        """
        Keep (time, episode, step) of one sensor_flags message.

        The time is the message's source timestamp (the publisher's DDS stamps it as it
        writes), so a step's interval is vision's publish to its next one, in either ring
        and the graph, whatever this process's thread was doing when it took the message.
        """
        self.stamps.append((info['source_timestamp'] * 1e-9, msg.episode, msg.step))

    def arm(self) -> None:
        """Before a graph run: announce recorder_ready once its vision is matched (_announce)."""
        from artplan_ros.nodes.common import QOS_LATCHED

        # a fresh latched publisher per run: the last run's announcement goes with the old one
        if self._ready_pub is not None:
            self.node.destroy_publisher(self._ready_pub)
        self._ready_pub = self.node.create_publisher(
            self._empty, f'{GRAPH_NS}/recorder_ready', QOS_LATCHED)
        self._armed_at, self._armed = None, True

    def _announce(self) -> None:
        """Publish recorder_ready READY_GRACE s after the graph's sensor_flags were matched."""
        if self.subs[1].get_publisher_count() == 0:
            self._armed_at = None
            return
        now = time.monotonic()
        if self._armed_at is None:
            self._armed_at = now
        elif now - self._armed_at >= self._grace:
            self._ready_pub.publish(self._empty())
            self._armed = False

    def take(self) -> list[tuple[float, int, int]]:
        """Return the stamps so far and start afresh (one probe serves every run of a bench)."""
        out, self.stamps = self.stamps, []
        return out

    def close(self) -> list[tuple[float, int, int]]:
        self.stop.set()
        self.thread.join(5)
        self.node.destroy_node()
        self.ctx.shutdown()
        return self.stamps


def step_intervals(stamps) -> tuple[list[float], float]:
    """
    Return the intervals between flags of one episode (step k-1 -> k, k >= 2) and the span.

    Step 0 -> 1 is left out: in the graph it holds the episode's classify and plan
    recall (per-episode work, counted in the 'all steps' row), not a lock-step move.
    """
    iv = [b[0] - a[0] for a, b in zip(stamps, stamps[1:])
          if b[1] == a[1] and b[2] == a[2] + 1 and a[2] >= 1]
    span = stamps[-1][0] - stamps[0][0] if len(stamps) > 1 else float('nan')
    return iv, span


def turnarounds(stamps) -> list[float]:
    """
    Return, per episode boundary, the seconds from an episode's last flags to the next's step 1.

    That interval holds the next episode's start, structure view and classify (the last
    one's commit goes beside them) and one lock-step move: the per-episode overhead plus a
    step, without the steps within episodes that the 'all steps' rate mixes in.
    """
    out, prev, boundary = [], None, None
    for t, ep, step in stamps:
        if prev is not None and ep != prev[1]:
            boundary = prev[0] if step <= 1 else None
        if boundary is not None and step == 1:
            out.append(t - boundary)
            boundary = None
        prev = (t, ep, step)
    return out


def _env(domain: int) -> dict:
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    env['PYTHONPATH'] = str(REPO) + os.pathsep + env.get('PYTHONPATH', '')
    return env


def run_ring(steps: int, domain: int, probe: 'Probe', mode: str = 'executor') -> dict:
    """Run the three ring processes once; returns the driver's RTTs and the probe's intervals."""
    env = _env(domain)
    probe.take()
    cmd = [sys.executable, '-m', 'bench.graph_speed', '--mode', mode, '--ring-node']
    relays = [subprocess.Popen(cmd + [r], env=env, stdin=subprocess.DEVNULL, cwd=REPO)
              for r in ('world', 'vision')]
    try:
        drv = subprocess.run(cmd + ['planner', '--steps', str(steps)], env=env, cwd=REPO,
                             stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=300)
    finally:
        for p in relays:
            p.send_signal(signal.SIGTERM)
        for p in relays:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        stamps = probe.take()
    if drv.returncode != 0:
        raise RuntimeError(f'ring driver failed: {drv.stderr[-2000:]}')
    line = [ln for ln in drv.stdout.splitlines() if ln.startswith('{')][-1]
    rtts = json.loads(line)['rtts']
    iv, _ = step_intervals([s for s in stamps if s[1] == 1])
    return {'rtts': rtts, 'intervals': iv}


def run_graph_once(scenarios: Path, domain: int, out_dir: Path, probe: 'Probe',
                   code: Path | None = None) -> dict:
    """
    Run the product's graph (run_graph) on a scenario file, with the probe on sensor_flags.

    `code`: the checkout whose nodes run (default this one): first on their PYTHONPATH and
    their working directory (`python -m` puts the working directory first on sys.path).
    """
    from artplan_ros.graph import run_graph

    env = _env(domain)
    if code is not None:
        env['PYTHONPATH'] = str(code) + os.pathsep + env['PYTHONPATH']
    here = os.getcwd()
    probe.take()
    probe.arm()
    t0 = time.perf_counter()
    try:
        os.chdir(code or REPO)
        results = run_graph(scenarios, seed=1, out_dir=out_dir, domain_id=domain, timeout=900,
                            env=env, namespace=GRAPH_NS,
                            params={'planner': {'wait_for_recorder': True}})
    finally:
        os.chdir(here)
        stamps = probe.take()
    wall = time.perf_counter() - t0
    iv, _ = step_intervals(stamps)
    steps = sum(r.moves for r in results)
    # the 'all steps' span runs from the first flags of the second episode the probe saw to
    # the last: the first one's classify waits for the recognizer's kernels (start-up, which
    # bench.startup measures; it took up to 18 s here on a loaded machine), not an episode's
    # overhead. Steps counted are the ones the probe saw in that span: a probe matched late
    # (DDS discovery on a loaded machine) misses the first episodes, and counting those too
    # would inflate the rate.
    later = [s for s in stamps if stamps and s[1] != stamps[0][1]]
    span = later[-1][0] - later[0][0] if len(later) > 1 else float('nan')
    seen = sum(1 for s in later if s[2] >= 1)
    # the same from the 3rd episode: since the recognizer loads its kernels once its first
    # classify is answered (the first episode's start-up, bench.startup), the 2nd episode's
    # classify waits for them (0.4-0.7 s here), which the span from the 2nd episode holds
    steady = [s for s in later if s[1] != later[0][1]]
    span3 = steady[-1][0] - steady[0][0] if len(steady) > 1 else float('nan')
    seen3 = sum(1 for s in steady if s[2] >= 1)
    return {'intervals': iv, 'span': span, 'wall': wall, 'steps': steps, 'seen': seen,
            'span3': span3, 'seen3': seen3,
            'turnarounds': turnarounds(stamps), 'turnarounds_steady': turnarounds(later),
            'episodes': len(results), 'flags': len(stamps),
            'planner_rate': planner_step_rate(out_dir / 'logs' / 'planner.log')}


def planner_step_rate(log: Path) -> float:
    """Return the planner's own count: moves / seconds in steps (its 'finished ...' log line)."""
    import re
    text = log.read_text(encoding='utf-8', errors='replace') if log.exists() else ''
    m = re.findall(r'\(([0-9.]+) steps/s\)', text)
    return float(m[-1]) if m else float('nan')


def run_experiment_cli(engine: str, out_dir: Path) -> float:
    """Wall time of the default `artplan experiment --engine ENGINE` (a fresh process)."""
    cmd = [sys.executable, '-m', 'artplan_ros', 'experiment', '--engine', engine,
           '--out', str(out_dir)]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=REPO, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                       timeout=1200)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}): {p.stderr[-2000:]}")
    return wall


def _pct(xs, q):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(q * len(xs)))] if xs else float('nan')


def run(quick: bool, repeats: int | None = None, write: bool = True,
        experiment: bool = True, baseline: Path | None = None) -> dict:
    repeats = repeats or (2 if quick else 3)
    steps = 1000 if quick else 3000
    scen = REPO / 'config' / 'scenarios' / ('random.yaml' if quick else 'training.yaml')
    domain, lock = allocate_domain()
    runs: dict[str, list] = {m: [] for m in RING_MODES}
    graphs, base_graphs = [], []
    tmp = Path(tempfile.mkdtemp(prefix='bench-graph-'))
    probe = Probe(domain)
    for r in range(repeats):
        order = RING_MODES + ('graph',) + (('baseline',) if baseline else ())
        for what in (order if r % 2 == 0 else order[::-1]):
            if what == 'graph':
                graphs.append(run_graph_once(scen, domain, tmp / f'g{r}', probe))
            elif what == 'baseline':
                base_graphs.append(run_graph_once(scen, domain, tmp / f'b{r}', probe,
                                                  code=baseline))
            else:
                runs[what].append(run_ring(steps, domain, probe, mode=what))
    probe.close()
    exp = {}
    if experiment:
        for r in range(1 if quick else 2):
            for eng in (('graph', 'inprocess') if r % 2 == 0 else ('inprocess', 'graph')):
                w = run_experiment_cli(eng, tmp / f'exp-{eng}-{r}')
                exp[eng] = min(exp.get(eng, w), w)
    lock.close()

    def rate(iv):
        return 1.0 / statistics.fmean(iv) if iv else float('nan')

    def key(x):         # a run the probe saw no step of (nan) never counts as the best
        r = rate(x['intervals'])
        return r if r == r else -1.0

    def all_steps(gs, span='span', seen='seen'):    # best, median 'all steps' rate of runs
        xs = [g[seen] / g[span] for g in gs if g[span] > 0]
        return (max(xs), statistics.median(xs)) if xs else (float('nan'), float('nan'))

    best = {m: max(v, key=key) for m, v in runs.items()}
    best_graph = max(graphs, key=key)
    graph_rate = rate(best_graph['intervals'])
    overall = best_graph['seen'] / best_graph['span']
    overall_best = all_steps(graphs)[0]
    steady_best, steady_median = all_steps(graphs, 'span3', 'seen3')
    ms = lambda v: v * 1e3  # noqa: E731
    labels = {'executor': 'bare ring, rclpy SingleThreadedExecutor (3 processes, same msgs/QoS)',
              'events': "bare ring, rclpy.experimental.EventsExecutor (the nodes' runtime)",
              'lean': 'bare ring, lean rcl wait loop (private rclpy API: the ceiling)'}

    def median_rate(xs):      # the median run: steadier than the best on a loaded machine
        rates = [r for r in (rate(x['intervals']) for x in xs) if r == r]
        return statistics.median(rates) if rates else float('nan')
    med = {m: median_rate(v) for m, v in runs.items()}
    med_graph = median_rate(graphs)
    rows = [[labels[m], f"{rate(x['intervals']):.0f}", f'{med[m]:.0f}',
             f"{1.0 / statistics.fmean(x['rtts']):.0f}",
             f"{ms(_pct(x['intervals'], .5)):.2f}", f"{ms(_pct(x['intervals'], .99)):.2f}",
             len(x['intervals']), '-'] for m, x in best.items()]
    rows += [
        [
            'our graph (EventsExecutor), steps within episodes',
            f'{graph_rate:.0f}',
            f'{med_graph:.0f}',
            '-',
            f"{ms(_pct(best_graph['intervals'], .5)):.2f}",
            f"{ms(_pct(best_graph['intervals'], .99)):.2f}",
            len(best_graph['intervals']),
            f"{best_graph['episodes']} episodes, {scen.name}",
        ],
        [
            'our graph, all steps / flags span from the 2nd episode (incl. episode start, '
            'classify, commit)',
            f'{overall:.0f}',
            '-',
            '-',
            '-',
            '-',
            best_graph['seen'],
            f"run_graph wall {best_graph['wall']:.1f} s, {best_graph['steps']} steps; "
            f'best run of this row {overall_best:.0f}',
        ],
        [
            "our graph, all steps / flags span from the 3rd episode (the 2nd one's classify "
            "waits for the recognizer's kernels, loaded once the first is answered)",
            f"{best_graph['seen3'] / best_graph['span3']:.0f}",
            f'{steady_median:.0f}',
            '-',
            '-',
            '-',
            best_graph['seen3'],
            f'best run of this row {steady_best:.0f}',
        ],
    ]
    if base_graphs:
        b_all, b_med = all_steps(base_graphs)
        t_all, t_med = all_steps(graphs)
        b_within = max(rate(g['intervals']) for g in base_graphs)
        b3_all, b3_med = all_steps(base_graphs, 'span3', 'seen3')
        rows.append([f'baseline graph ({baseline}), steps within episodes / all steps from the '
                     '2nd episode / from the 3rd (best run)',
                     f'{b_within:.0f} / {b_all:.0f} / {b3_all:.0f}',
                     f'{median_rate(base_graphs):.0f}', '-', '-', '-',
                     '-', f'all steps median {b_med:.0f} / {b3_med:.0f} (this tree: {t_med:.0f} '
                     f'/ {steady_median:.0f})'])
    vs_exec = graph_rate / rate(best['executor']['intervals'])
    vs_lean = graph_rate / rate(best['lean']['intervals'])
    vs_lean_median = med_graph / med['lean']
    # each repeat runs the lean ring and the graph one after the other (the order alternates),
    # so a pair saw about the same load: the ratio of each pair, as well as best and median
    paired = [rate(g['intervals']) / rate(x['intervals']) for g, x in zip(graphs, runs['lean'])]
    paired_ok = [r for r in paired if r == r]
    targets = [
        [
            'graph lock-step rate >= 1.0x the executor-spun bare ring',
            f'{vs_exec:.2f}x',
            verdict(vs_exec >= 1.0),
        ],
        [
            'graph lock-step rate >= 0.8x the lean rcl ring',
            f'{vs_lean:.2f}x',
            verdict(vs_lean >= 0.8),
        ],
        [
            'the same, median run against median run',
            f'{vs_lean_median:.2f}x',
            verdict(vs_lean_median >= 0.8),
        ],
        [
            'the same, each graph run against the lean ring run next to it (lowest, median)',
            f"{', '.join(f'{r:.2f}' for r in paired)}: lowest "
            f"{min(paired_ok, default=float('nan')):.2f}x, median "
            f"{statistics.median(paired_ok) if paired_ok else float('nan'):.2f}x",
            verdict(bool(paired_ok) and len(paired_ok) == len(paired) and min(paired_ok) >= 0.8),
        ],
        [
            "EventsExecutor bare ring vs lean rcl ring (the runtime's own cost)",
            f"{rate(best['events']['intervals']) / rate(best['lean']['intervals']):.2f}x",
            'reference',
        ],
        [
            'graph steps including episode overhead >= 0.7x the lean ring (best run)',
            f"{overall_best / rate(best['lean']['intervals']):.2f}x",
            verdict(overall_best / rate(best['lean']['intervals']) >= 0.7),
        ],
        [
            'the same, all steps from the 3rd episode (best run; median run against median run)',
            f"{steady_best / rate(best['lean']['intervals']):.2f}x; "
            f"{steady_median / med['lean']:.2f}x",
            verdict(steady_best / rate(best['lean']['intervals']) >= 0.7),
        ],
        [
            "graph: the planner's own count (moves / seconds in steps), same run / best run",
            f"{best_graph['planner_rate']:.0f} / {max(g['planner_rate'] for g in graphs):.0f} "
            'steps/s',
            'reference',
        ],
    ]

    def turn(gs, key='turnarounds'):    # median / mean turnaround (ms), every boundary of runs
        xs = [x for g in gs for x in g[key]]
        return (f'{ms(statistics.median(xs)):.2f} / {ms(statistics.fmean(xs)):.2f}' if xs
                else '-')
    targets.append(["graph: episode turnaround, last flags -> the next episode's step-1 flags "
                    '(every run), median / mean ms', turn(graphs)
                    + (f' (baseline {turn(base_graphs)})' if base_graphs else ''), 'reference'])
    steady = 'turnarounds_steady'
    targets.append(['the same without the 1st -> 2nd episode boundary (the kernels load then), '
                    'median / mean ms', turn(graphs, steady)
                    + (f' (baseline {turn(base_graphs, steady)})' if base_graphs else ''),
                    'reference'])
    if base_graphs:
        targets.append(['graph steps including episode overhead: this tree / baseline (best; '
                        'median)', f'{t_all / b_all:.2f}x; {t_med / b_med:.2f}x', 'reference'])
    if exp:
        targets.append(['default `artplan experiment` over the graph < 60 s',
                        f"{exp['graph']:.1f} s", verdict(exp['graph'] < 60)])
        targets.append(['default `artplan experiment` in process (reference)',
                        f"{exp['inprocess']:.1f} s (graph / inprocess = "
                        f"{exp['graph'] / exp['inprocess']:.1f}x)", 'reference'])
    body = '\n'.join(
        [
            f'Best and median of {repeats} alternating runs each; ring {steps} round trips; the '
            'probe (a passive `sensor_flags` subscriber in the benchmark process) times both the '
            'same way; a graph run starts once the probe sees it (it announces recorder_ready). '
            'Steps/s = 1 / mean interval between consecutive flags of one episode (step k-1 -> k, '
            "k >= 2: step 0 -> 1 holds the episode's classify). A message's time is its DDS "
            "source timestamp (vision's write) and the probe's queue is deep, so a probe that "
            'lags on a loaded machine neither loses steps nor shortens intervals (with depth 10 '
            "it lost the oldest of a backlog and kept the burst's short intervals, which "
            'overrated the fastest ring); the probe takes each message straight from an rcl '
            'wait set.',
            '',
            md_table(
                [
                    'contender',
                    'steps/s (probe, best run)',
                    'steps/s (probe, median run)',
                    'steps/s (driver RTT)',
                    'p50 ms',
                    'p99 ms',
                    'steps timed',
                    'notes',
                ],
                rows,
            ),
            '',
            md_table(['target', 'measured', 'verdict'], targets),
            '',
            'All runs (steps/s by probe): '
            + '; '.join(
                f'{m} ring ' + ', '.join(f"{rate(x['intervals']):.0f}" for x in v)
                for m, v in runs.items()
            )
            + '; graph '
            + ', '.join(f"{rate(x['intervals']):.0f}" for x in graphs)
            + " (the planner's own count in the same runs: "
            + ', '.join(f"{x['planner_rate']:.0f}" for x in graphs)
            + '; all steps from the 2nd episode: '
            + ', '.join(f"{x['seen'] / x['span']:.0f}" for x in graphs)
            + '; from the 3rd: '
            + ', '.join(f"{x['seen3'] / x['span3']:.0f}" for x in graphs) + ')'
            + (('; baseline graph ' + ', '.join(f"{rate(x['intervals']):.0f}" for x in base_graphs)
                + ' (all steps: ' + ', '.join(f"{x['seen'] / x['span']:.0f}" for x in base_graphs)
                + '; from the 3rd: '
                + ', '.join(f"{x['seen3'] / x['span3']:.0f}" for x in base_graphs)
                + ')') if base_graphs else '')
            + (
                ('; experiment wall s: ' + ', '.join(f'{k} {v:.1f}' for k, v in exp.items()))
                if exp
                else ''
            ),
        ]
    )
    report('Graph speed: node graph vs bare rclpy ring', body, 'bench.graph_speed', write)
    return {'rings': {m: rate(x['intervals']) for m, x in best.items()}, 'graph': graph_rate,
            'vs_executor': vs_exec, 'vs_lean': vs_lean, 'experiment': exp}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument('--quick', action='store_true')
    ap.add_argument('--repeats', type=int)
    ap.add_argument('--no-experiment', action='store_true', help='skip the experiment wall times')
    ap.add_argument('--no-write', action='store_true')
    ap.add_argument('--baseline', type=Path, metavar='DIR',
                    help="another checkout whose graph runs alternate with this tree's")
    ap.add_argument('--ring-node', metavar='ROLE', help=argparse.SUPPRESS)
    ap.add_argument('--mode', choices=RING_MODES, default='executor', help=argparse.SUPPRESS)
    ap.add_argument('--steps', type=int, default=1000, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.ring_node:
        return ring_node(a.ring_node, a.steps, warmup=20, mode=a.mode)
    if a.baseline is not None and not (a.baseline / 'artplan_ros').is_dir():
        ap.error(f'--baseline {a.baseline}: no artplan_ros package in it')
    run(a.quick, a.repeats, not a.no_write, not a.no_experiment,
        a.baseline.resolve() if a.baseline else None)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
