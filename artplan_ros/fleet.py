# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Fleet mode: K robots (/robot1../robotK) that pool what they learn in ONE experience.

Each robot runs its own world, vision and planner: the one launch file
(launch/artplan.launch.yaml, read by bringup) with `--nodes world,vision,planner
--namespace /robotN` and the launch arguments scenario_file, classify and
commit_episode (the remaps); one recognizer (`bringup --nodes recognizer
--namespace /fleet`) holds the single Experience (ART network + plan library +
k) that every robot classifies against and commits to. The recognizer node
spins one single-threaded executor (nodes/common.make_executor) and its service
callbacks share the node's default mutually exclusive group, so requests are
handled strictly one at a time: concurrent robots never interleave inside
recall or commit.

Serialising is not ordering. With `schedule="turns"` (the default) a sequencer
(`/fleet/sequencer`, run in this process) sits between the planners and the
recognizer (the planners' `classify` / `commit_episode` are remapped to it) and
lets the robots take turns per episode in a fixed order: robot1 episode 0,
robot2 episode 0, ..., robotK episode 0, robot1 episode 1, ... A robot's
classify waits until it is its turn; its commit passes the turn on. So the
experience sees one fixed sequence of recall/commit calls, every planner owns
its own random generator (seed + robot number - 1, seeded once), and the
episodes of a seed are exactly those of `run_fleet_inprocess` (the same core
calls in the same order, no ROS). With `schedule="free"` the sequencer only
forwards and counts: robots run concurrently, the recognizer still serialises,
but which robot's request comes first depends on timing, so the results are
not reproducible (each robot's own episodes stay valid).

Like a single graph run, a fleet run is isolated (docs/architecture.md, "Runs"):
everything lives under `/artplan/<run id>/` (`.../robotN`, `.../fleet`) and every
node gets the run id, so two fleets on one domain cannot mix.

The scenario set is dealt out round-robin: robot i gets scenarios i, i+K,
i+2K, ... of the file, so under `turns` the experience sees the views in file
order whatever K is.

    python -m artplan_ros.fleet --robots K --scenarios FILE --seed N --out DIR
            [--schedule turns|free] [--knowledge FILE] [--domain-id D] [--timeout S]

writes DIR/fleet-results.json (every episode with its robot, plus the counts and
the recognizer's request rate), DIR/scenarios/robotN.yaml and DIR/logs/.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import threading
import time
from typing import Sequence

from artplan_ros.core.scenarios import dump_scenarios, load_scenarios, Scenario
from artplan_ros.core.types import EpisodeResult

FLEET_NS = '/fleet'
SEQUENCER = 'sequencer'
SCHEDULES = ('turns', 'free')


class FleetError(RuntimeError):
    """The fleet run failed; the message names the robot or node and quotes its log."""


def robot_name(i: int) -> str:
    """Robot i (0-based) -> '/robot<i+1>' (its namespace, and the name it sends the recognizer)."""
    return f'/robot{i + 1}'


def robot_seed(seed: int, i: int) -> int:
    """Return the planner seed of robot i (0-based): seed + i, so robot1's seed is the fleet's."""
    return int(seed) + i


def deal(scenarios: Sequence[Scenario], robots: int) -> list[list[Scenario]]:
    """Round-robin shares: robot i gets scenarios i, i+K, i+2K, ..."""
    if robots < 1:
        raise ValueError('a fleet needs at least one robot')
    if robots > len(scenarios):
        raise ValueError(
            f'{robots} robots but only {len(scenarios)} scenarios: every robot needs one')
    return [list(scenarios[i::robots]) for i in range(robots)]


def turn_order(counts: Sequence[int]) -> list[tuple[int, int]]:
    """Return the (robot, episode) order of the `turns` schedule for these episode counts."""
    return [(i, j) for j in range(max(counts, default=0)) for i, n in enumerate(counts) if j < n]


@dataclass
class FleetEpisode:
    """One episode of one robot: its share index (`result.index`) and file position (`order`)."""

    robot: str
    order: int               # position in the scenario file (= turn position under `turns`)
    result: EpisodeResult

    def to_dict(self) -> dict:
        return {'robot': self.robot, 'order': self.order, **self.result.to_dict()}


def _core_objects(params: dict | None):
    from artplan_ros.core.experience import Experience
    from artplan_ros.core.vision import VisionSensor
    from artplan_ros.experiment import core_params

    p = core_params() if params is None else params
    return p, Experience(**p.get('recognizer', {})), VisionSensor(**p.get('vision', {}))


def run_fleet_inprocess(scenarios: Sequence[Scenario], robots: int, seed: int, *,
                        params: dict | None = None, phase: str = 'run',
                        shared: bool = True) -> list[FleetEpisode]:
    """
    Run the fleet without ROS.

    K planners, one Experience (or one each with shared=False), episodes in the `turns`
    order. `params`: core_params()-style dict (default config/artplan.yaml).
    """
    from artplan_ros.core.engine import run_episode
    from artplan_ros.core.planner import Planner

    shares = deal(scenarios, robots)
    p, experience, vision = _core_objects(params)
    experiences = [experience if shared or i == 0 else _core_objects(p)[1] for i in range(robots)]
    planners = [Planner(robot_seed(seed, i), **p.get('planner', {})) for i in range(robots)]
    out = []
    for i, j in turn_order([len(s) for s in shares]):
        res = run_episode(shares[i][j], planners[i], experiences[i], vision, index=j, phase=phase)
        out.append(FleetEpisode(robot_name(i), j * robots + i, res))
    return out


def summarize(episodes: Sequence[FleetEpisode]) -> dict:
    """Episodes that had to search vs solved from (shared) experience, per robot and in all."""
    def counts(eps) -> dict:
        rs = [e.result for e in eps]
        return {'episodes': len(rs),
                'searched': sum(bool(r.searched) for r in rs),
                'from_experience': sum(bool(r.used_plan and not r.searched) for r in rs),
                'reached_goal': sum(bool(r.reached_goal) for r in rs),
                'moves': sum(int(r.moves) for r in rs)}
    robots = sorted({e.robot for e in episodes}, key=lambda n: int(n.lstrip('/robot') or 0))
    out = counts(episodes)
    out['per_robot'] = {r: counts([e for e in episodes if e.robot == r]) for r in robots}
    return out


# ---------------------------------------------------------------------------
# The sequencer: a node in this process between the planners and the recognizer


class Sequencer:
    """
    `/fleet/sequencer/{classify,commit_episode}`: forwards to `/fleet/{classify,commit_episode}`.

    `turns`: a classify of robot r for its episode e waits until it is r's turn and e
    is r's next episode; the commit of that episode forwards and passes the turn on
    (to the next robot in order with episodes left). A repeated request (planner
    retry) is forwarded when its turn holds, so the recognizer's per-robot cache
    answers it; a request for an episode already committed is not learned again.
    `free`: forward at once. Every forwarded request is logged with its time.
    """

    def __init__(self, robots: Sequence[str], counts: Sequence[int], schedule: str,
                 domain_id: int, forward_timeout: float = 120.0, namespace: str = FLEET_NS):
        from artplan_msgs.srv import Classify, CommitEpisode
        import rclpy
        from rclpy.callback_groups import ReentrantCallbackGroup
        from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor

        if schedule not in SCHEDULES:
            raise ValueError(f'schedule must be one of {SCHEDULES}, got {schedule!r}')
        self.order, self.counts = list(robots), dict(zip(robots, counts))
        self.schedule, self.forward_timeout = schedule, forward_timeout
        self.turn = 0
        self.committed = {r: 0 for r in self.order}
        self.cond = threading.Condition()
        self.closed = False
        self.log: list[tuple[float, str, str, int]] = []      # (time, op, robot, episode)
        self.busy: list[float] = []                           # recognizer round trips, s
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=int(domain_id))
        self.node = rclpy.create_node(SEQUENCER, namespace=namespace, context=self.context)
        self.client_node = rclpy.create_node(SEQUENCER + '_client', namespace=namespace,
                                             context=self.context)
        group = ReentrantCallbackGroup()
        self.node.create_service(Classify, '~/classify', self._on_classify, callback_group=group)
        self.node.create_service(CommitEpisode, '~/commit_episode',
                                 self._on_commit, callback_group=group)
        self.classify_cli = self.client_node.create_client(Classify, 'classify')
        self.commit_cli = self.client_node.create_client(CommitEpisode, 'commit_episode')
        self.executor = MultiThreadedExecutor(
            num_threads=2 * len(self.order) + 4, context=self.context)
        self.executor.add_node(self.node)
        self.client_executor = SingleThreadedExecutor(context=self.context)
        self.client_executor.add_node(self.client_node)
        self.threads = [threading.Thread(target=ex.spin, daemon=True, name=f'sequencer-{k}')
                        for k, ex in (('serve', self.executor), ('client', self.client_executor))]
        for t in self.threads:
            t.start()

    # --- turns ---------------------------------------------------------------
    def _state(self, robot: str, episode: int) -> str:
        """Return 'go', 'wait', 'done' (episode committed) or 'unknown' (not in the fleet)."""
        if robot not in self.committed:
            return 'unknown'
        if episode < self.committed[robot]:
            return 'done'
        if self.schedule == 'free':
            return 'go'
        return (
            'go' if self.order[self.turn] == robot and episode == self.committed[robot] else 'wait'
        )

    def _wait(self, robot: str, episode: int) -> str:
        with self.cond:
            while not self.closed:
                state = self._state(robot, episode)
                if state != 'wait':
                    return state
                self.cond.wait(0.5)
        return 'closed'

    def _pass_turn(self, robot: str, episode: int) -> None:
        with self.cond:
            if episode != self.committed[robot]:
                return
            self.committed[robot] += 1
            n = len(self.order)
            for step in range(1, n + 1):
                cand = (self.turn + step) % n
                if self.committed[self.order[cand]] < self.counts[self.order[cand]]:
                    self.turn = cand
                    break
            self.cond.notify_all()

    def _forward(self, client, request, op: str):
        if not client.wait_for_service(timeout_sec=self.forward_timeout):
            return None
        t0 = time.monotonic()
        done = threading.Event()
        fut = client.call_async(request)
        fut.add_done_callback(lambda _f: done.set())
        if not done.wait(self.forward_timeout):
            client.remove_pending_request(fut)
            return None
        t1 = time.monotonic()
        with self.cond:
            self.log.append((t1, op, request.robot, int(request.episode)))
            self.busy.append(t1 - t0)
        return fut.result()

    def _on_classify(self, req, resp):
        state = self._wait(req.robot, int(req.episode))
        if state == 'go':
            out = self._forward(self.classify_cli, req, 'classify')
            if out is not None:
                return out
            state = 'the recognizer did not answer'
        resp.ok, resp.error = (
            False,
            f"sequencer: {state} (robot '{req.robot}', episode {req.episode})",
        )
        return resp

    def _on_commit(self, req, resp):
        state = self._wait(req.robot, int(req.episode))
        if state in ('go', 'done'):       # 'done': a retry; the recognizer's cache answers it
            out = self._forward(self.commit_cli, req, 'commit')
            if out is not None:
                if state == 'go' and out.ok:
                    self._pass_turn(req.robot, int(req.episode))
                return out
            state = 'the recognizer did not answer'
        resp.ok, resp.error = (
            False,
            f"sequencer: {state} (robot '{req.robot}', episode {req.episode})",
        )
        return resp

    def stats(self) -> dict:
        """Forward requests, their span and rate, and the recognizer's mean round trip."""
        with self.cond:
            log, busy = list(self.log), list(self.busy)
        if not log:
            return {'requests': 0, 'span_s': 0.0, 'rate_per_s': 0.0, 'mean_round_trip_ms': 0.0}
        span = log[-1][0] - log[0][0]
        return {'requests': len(log), 'classify': sum(op == 'classify' for _, op, _, _ in log),
                'commit': sum(op == 'commit' for _, op, _, _ in log), 'span_s': span,
                'rate_per_s': (len(log) - 1) / span if span > 0 else 0.0,
                'mean_round_trip_ms': 1000.0 * sum(busy) / len(busy)}

    def order_log(self) -> list[tuple[str, str, int]]:
        with self.cond:
            return [(op, r, e) for _, op, r, e in self.log]

    def close(self) -> None:
        with self.cond:
            self.closed = True
            self.cond.notify_all()
        for ex in (self.executor, self.client_executor):
            ex.shutdown(timeout_sec=2.0)
        for n in (self.node, self.client_node):
            n.destroy_node()
        self.context.try_shutdown()


# ---------------------------------------------------------------------------
# The fleet over the node graph


@dataclass
class FleetRun:
    """What run_fleet returns."""

    episodes: list[FleetEpisode]
    wall_s: float
    requests: dict
    order: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return {
            'summary': summarize(self.episodes),
            'wall_s': self.wall_s,
            'requests': self.requests,
            'episodes': [e.to_dict() for e in self.episodes],
        }


def _stop(proc: subprocess.Popen, timeout: float = 15.0) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def _tail(path: Path, lines: int = 12) -> str:
    try:
        return '\n'.join(path.read_text(encoding='utf-8', errors='replace').splitlines()[-lines:])
    except OSError:
        return ''


def run_fleet(scenarios_file, robots: int, *, seed: int, out_dir, schedule: str = 'turns',
              knowledge=None, params: dict | None = None, domain_id: int | None = None,
              env: dict | None = None, timeout: float = 1800.0, phase: str = 'run') -> FleetRun:
    """
    Run the scenario file on a fleet of `robots` graphs sharing one recognizer.

    `params`: per node extra parameters ({'planner': {...}, 'recognizer': {...}, ...}),
    on top of config/artplan.yaml. Raises FleetError naming the failing robot.
    """
    from artplan_ros.core.persistence import FALLBACK_NAME
    from artplan_ros.graph import (_check_saved, _episodes_in, new_run_id, result_from_dict,
                                   run_namespace, write_params_file)

    run_env = dict(os.environ if env is None else env)
    run_env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    if domain_id is None:
        domain_id = int(run_env.get('ROS_DOMAIN_ID', '0') or 0)
    run_env['ROS_DOMAIN_ID'] = str(int(domain_id))
    out = Path(out_dir)
    logs, scen_dir = out / 'logs', out / 'scenarios'
    for d in (logs, scen_dir):
        d.mkdir(parents=True, exist_ok=True)
    shares = deal(load_scenarios(scenarios_file), robots)
    names = [robot_name(i) for i in range(robots)]
    extra = {k: dict(v) for k, v in (params or {}).items()}
    # every robot and the recognizer: the one launch file (bringup reads it) with a namespace
    bringup = [sys.executable, '-m', 'artplan_ros.nodes.bringup']

    run_id = new_run_id()
    base_ns = run_namespace(run_id)
    fleet_ns = base_ns + FLEET_NS
    rec = {**extra.get('recognizer', {}), 'run_id': run_id}
    knowledge_before = _episodes_in(knowledge)
    if knowledge is not None:
        rec['knowledge_file'] = str(Path(knowledge).resolve())
        rec['knowledge_fallback'] = str(out.resolve() / FALLBACK_NAME)
    rec_params = write_params_file(out / 'recognizer-params.yaml', {}, {'recognizer': rec})
    procs: dict[str, subprocess.Popen] = {}
    results_files = {}

    def start(name: str, argv: list[str]) -> None:
        (logs / name).mkdir(parents=True, exist_ok=True)
        with open(logs / f'{name}.log', 'ab') as fh:
            procs[name] = subprocess.Popen(argv, env=run_env, stdout=fh, stderr=subprocess.STDOUT,
                                           stdin=subprocess.DEVNULL, start_new_session=True)

    t0 = time.monotonic()
    seq = Sequencer(names, [len(s) for s in shares], schedule, domain_id, namespace=fleet_ns)
    target = f'{fleet_ns}/{SEQUENCER}/'            # free: the sequencer forwards without waiting
    try:
        start(
            'recognizer',
            bringup
            + [
                '--params-file',
                str(rec_params),
                '--namespace',
                fleet_ns,
                '--nodes',
                'recognizer',
                '--log-dir',
                str(logs / 'recognizer'),
            ],
        )
        for i, (name, share) in enumerate(zip(names, shares)):
            tag = name.strip('/')
            sfile = scen_dir / f'{tag}.yaml'
            sfile.write_text(dump_scenarios(share), encoding='utf-8')
            results_files[name] = out / f'{tag}-results.jsonl'
            results_files[name].unlink(missing_ok=True)
            planner = {
                'service_timeout': 30.0,
                'max_retries': 100,
                **extra.get('planner', {}),
                'seed': robot_seed(seed, i),
                'phase': phase,
                'start_index': 0,
                'results_file': str(results_files[name].resolve()),
                'run_id': run_id,
                'robot': name,
            }
            per_node = {k: {**extra.get(k, {}), 'run_id': run_id} for k in ('world', 'vision')}
            per_node['planner'] = planner
            pfile = write_params_file(out / f'{tag}-params.yaml', {}, per_node)
            start(tag, bringup + ['--params-file', str(pfile), '--namespace', base_ns + name,
                                  '--nodes', 'world,vision,planner', '--log-dir', str(logs / tag),
                                  f'scenario_file:={sfile.resolve()}',      # the launch arguments
                                  f'classify:={target}classify',
                                  f'commit_episode:={target}commit_episode',
                                  f'resume:={fleet_ns}/resume'])
        deadline = t0 + timeout
        robots_left = set(names)
        while robots_left:
            for name in list(robots_left):
                tag = name.strip('/')
                rc = procs[tag].poll()
                if rc is None:
                    continue
                robots_left.discard(name)
                if rc != 0:
                    raise FleetError(f'robot {name} failed (bringup exit code {rc}); logs in '
                                     f'{logs / tag}\n'
                                     f"{_tail(logs / f'{tag}.log')}\n--- planner.log ---\n"
                                     f"{_tail(logs / tag / 'planner.log')}")
            if procs['recognizer'].poll() is not None:
                raise FleetError(f'the recognizer stopped (exit code '
                                 f"{procs['recognizer'].returncode}); "
                                 f"logs in {logs / 'recognizer'}\n"
                                 f"{_tail(logs / 'recognizer' / 'recognizer.log')}")
            if time.monotonic() > deadline:
                raise FleetError(f'fleet run timed out after {timeout:.0f} s; robots still '
                                 f'running: '
                                 f'{sorted(robots_left)}; logs in {logs}')
            time.sleep(0.1)
        wall = time.monotonic() - t0
        requests = seq.stats()
        order = seq.order_log()
    finally:
        for p in procs.values():
            _stop(p)
        seq.close()

    episodes = []
    for i, name in enumerate(names):
        lines = results_files[name].read_text(encoding='utf-8').splitlines()
        for line in lines:
            if line.strip():
                res = result_from_dict(json.loads(line))
                episodes.append(FleetEpisode(name, res.index * robots + i, res))
    episodes.sort(key=lambda e: e.order)
    if knowledge is not None:       # every robot's episode is in the shared file, or the run fails
        _check_saved(
            Path(knowledge),
            knowledge_before + len(episodes),
            out.resolve() / FALLBACK_NAME,
            logs / 'recognizer',
        )
    return FleetRun(episodes, wall, requests, order)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='python -m artplan_ros.fleet',
                                 description=__doc__.strip().split('\n\n')[0])
    ap.add_argument('--robots', type=int, required=True,
                    help='number of robots K (/robot1../robotK)')
    ap.add_argument('--scenarios', required=True,
                    help='scenario YAML file, dealt round-robin to the robots')
    ap.add_argument('--seed', type=int, required=True,
                    help="fleet seed; robot i's planner gets seed + i - 1")
    ap.add_argument('--out', required=True,
                    help='output folder (fleet-results.json, logs/, scenarios/)')
    ap.add_argument('--schedule', choices=SCHEDULES, default='turns',
                    help='turns: robots take turns per episode (deterministic); free: concurrent')
    ap.add_argument('--knowledge', default=None, help="the shared recognizer's knowledge file")
    ap.add_argument('--domain-id', type=int, default=None,
                    help="ROS_DOMAIN_ID (default: the environment's)")
    ap.add_argument('--timeout', type=float, default=1800.0, help='seconds for the whole run')
    args = ap.parse_args(argv)
    try:
        run = run_fleet(args.scenarios, args.robots, seed=args.seed, out_dir=args.out,
                        schedule=args.schedule, knowledge=args.knowledge, domain_id=args.domain_id,
                        timeout=args.timeout)
    except (
        FleetError,
        ValueError,
        OSError,
        RuntimeError,
    ) as exc:  # RuntimeError: KnowledgeNotSaved
        print(f'fleet: error: {exc}', file=sys.stderr)
        return 1
    doc = {'robots': args.robots, 'seed': args.seed, 'schedule': args.schedule,
           'scenarios': str(args.scenarios), **run.to_dict()}
    out = Path(args.out) / 'fleet-results.json'
    out.write_text(json.dumps(doc, indent=1), encoding='utf-8')
    s = doc['summary']
    print(f"{args.robots} robots, {s['episodes']} episodes: {s['searched']} searched, "
          f"{s['from_experience']} solved from shared experience, {s['reached_goal']} reached the "
          f'goal; '
          f"wall {run.wall_s:.1f} s; recognizer {run.requests.get('requests', 0)} requests at "
          f"{run.requests.get('rate_per_s', 0.0):.1f}/s -> {out}")
    return 0


if __name__ == '__main__':
    sys.exit(main())
