# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The graph split across two hosts: two network namespaces joined by one veth pair.

Host A runs `bringup --nodes world,vision`, host B `bringup --nodes planner,recognizer`.
Each host also gets its own /dev/shm (a tmpfs mounted in the host's private mount
namespace), so Fast DDS cannot pass data through shared memory: whatever reaches the
other host crossed the veth. Discovery: ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST plus
ROS_STATIC_PEERS=<the peer's veth address> (unicast only; the only addresses ever
targeted are loopback and the two veth addresses this test assigned).
"""

from __future__ import annotations

from dataclasses import dataclass
import itertools
import json
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time

import pytest
from ros_helpers import PARAMS_FILE, REPO, SMOKE

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SEED = 11
_COUNTER = itertools.count()
#: run a command in a private /dev/shm (ip netns exec already gave it its own mount namespace)
_OWN_SHM = 'mount -t tmpfs -o size=256m,mode=1777 artplan-shm /dev/shm && exec "$@"'


def _ip(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(['ip', *args], check=check, capture_output=True, text=True, timeout=30)


def _netns_unavailable() -> str | None:
    """Why this machine cannot make test hosts (None: it can)."""
    if shutil.which('ip') is None:
        return "iproute2's `ip` is not installed: cannot create network namespaces"
    if os.geteuid() != 0:
        return 'creating network namespaces (`ip netns add`) needs root'
    probe = f'artplan-probe{os.getpid()}'
    res = _ip('netns', 'add', probe, check=False)
    if res.returncode != 0:
        return f'`ip netns add` failed here: {res.stderr.strip()}'
    try:
        res = _ip('netns', 'exec', probe, 'sh', '-c', _OWN_SHM, 'sh', 'true', check=False)
    finally:
        _ip('netns', 'del', probe, check=False)
    if res.returncode != 0:
        return f'cannot give a test host its own /dev/shm (mount tmpfs): {res.stderr.strip()}'
    return None


@dataclass
class Host:
    """One test host: a network namespace with one end of the veth pair."""

    ns: str
    dev: str
    addr: str

    def counters(self) -> dict[str, int]:
        """Packets and bytes the veth end sent and received so far."""
        out = json.loads(_ip('-j', '-s', '-n', self.ns, 'link', 'show', 'dev', self.dev).stdout)
        st = out[0]['stats64']
        return {'tx_packets': st['tx']['packets'], 'rx_packets': st['rx']['packets'],
                'tx_bytes': st['tx']['bytes'], 'rx_bytes': st['rx']['bytes']}

    def pids(self) -> list[int]:
        res = _ip('netns', 'pids', self.ns, check=False)
        return [int(p) for p in res.stdout.split()]


def _kill_pids(pids: list[int], sig: int) -> None:
    for pid in pids:
        try:
            os.kill(pid, sig)
        except ProcessLookupError:
            pass


@pytest.fixture
def two_hosts():
    """(host A, host B): namespaces + a veth pair on a private /30; removed afterwards."""
    reason = _netns_unavailable()
    if reason:
        pytest.skip(reason)
    tag = f'{os.getpid() % 100000}{next(_COUNTER)}'
    third, fourth = (os.getpid() >> 6) % 256, (os.getpid() % 64) * 4
    a = Host(f'artplan-a{tag}', f'apva{tag}', f'10.213.{third}.{fourth + 1}')
    b = Host(f'artplan-b{tag}', f'apvb{tag}', f'10.213.{third}.{fourth + 2}')
    try:
        for h in (a, b):
            _ip('netns', 'add', h.ns)
        _ip('link', 'add', a.dev, 'type', 'veth', 'peer', 'name', b.dev)
        for h in (a, b):
            _ip('link', 'set', h.dev, 'netns', h.ns)
            _ip('-n', h.ns, 'addr', 'add', f'{h.addr}/30', 'dev', h.dev)
            _ip('-n', h.ns, 'link', 'set', 'lo', 'up')
            _ip('-n', h.ns, 'link', 'set', h.dev, 'up')
        yield a, b
    finally:
        for h in (a, b):                       # only processes this test started live there
            _kill_pids(h.pids(), signal.SIGTERM)
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and any(h.pids() for h in (a, b)):
            time.sleep(0.2)
        for h in (a, b):
            _kill_pids(h.pids(), signal.SIGKILL)
            _ip('netns', 'del', h.ns, check=False)   # takes its veth end with it
        _ip('link', 'del', a.dev, check=False)       # if setup stopped before the move


class Launch:
    """bringup processes on the test hosts; every one is stopped in teardown."""

    def __init__(self, log_dir: Path):
        self.log_dir, self.procs = log_dir, []

    def bringup(
        self, host: Host, env: dict, nodes: str, params: Path, name: str
    ) -> subprocess.Popen:
        argv = ['ip', 'netns', 'exec', host.ns, 'sh', '-c', _OWN_SHM, 'sh',
                sys.executable, '-m', 'artplan_ros.nodes.bringup', '--nodes', nodes,
                '--params-file', str(PARAMS_FILE), '--params-file', str(params),
                '--log-dir', str(self.log_dir / name)]
        with open(self.log_dir / f'{name}.log', 'wb') as out:
            p = subprocess.Popen(argv, env=env, stdout=out, stderr=subprocess.STDOUT,
                                 stdin=subprocess.DEVNULL, start_new_session=True, cwd=REPO)
        self.procs.append(p)
        return p

    def stop_all(self) -> None:
        for p in self.procs:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in self.procs:
            try:
                p.wait(15)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(5)

    def log(self, name: str) -> str:
        parts = [(self.log_dir / f'{name}.log')] + sorted((self.log_dir / name).glob('*.log'))
        return '\n'.join(f"--- {f.name} ---\n{f.read_text(errors='replace')[-3000:]}"
                         for f in parts if f.exists())


@pytest.fixture
def launch(tmp_path):
    group = Launch(tmp_path)
    try:
        yield group
    finally:
        group.stop_all()


def _host_env(ros_env: dict, peer: str | None) -> dict:
    env = dict(ros_env)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_STATIC_PEERS', None)
    if peer is not None:
        env['ROS_STATIC_PEERS'] = peer
    return env


def _params(path: Path, results: Path, planner_extra: dict | None = None) -> Path:
    from artplan_ros.graph import write_params_file
    planner = {'seed': SEED, 'results_file': str(results), **(planner_extra or {})}
    return write_params_file(
        path, {}, {'world': {'scenario_file': str(SMOKE)}, 'planner': planner}
    )


def _inprocess(scenarios_file: Path, seed: int):
    """Return the reference: the in-process engine with config/artplan.yaml's values."""
    from artplan_ros.core.engine import run_scenarios
    from artplan_ros.core.experience import Experience
    from artplan_ros.core.planner import Planner
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.core.vision import VisionSensor
    from artplan_ros.experiment import core_params

    p = core_params(PARAMS_FILE)
    return run_scenarios(
        load_scenarios(scenarios_file),
        Planner(seed, **p.get('planner', {})),
        Experience(**p.get('recognizer', {})),
        VisionSensor(**p.get('vision', {})),
    )


def test_split_graph_over_a_veth_equals_inprocess(two_hosts, launch, ros_env, tmp_path):
    """world+vision on host A, planner+recognizer on host B: the in-process engine's episodes."""
    from artplan_ros.graph import result_from_dict

    a, b = two_hosts
    results = tmp_path / 'results.jsonl'
    params = _params(tmp_path / 'params.yaml', results)
    before = {h.ns: h.counters() for h in (a, b)}
    host_a = launch.bringup(a, _host_env(ros_env, b.addr), 'world,vision', params, 'host-a')
    host_b = launch.bringup(b, _host_env(ros_env, a.addr), 'planner,recognizer', params, 'host-b')
    try:
        rc = host_b.wait(400)
    except subprocess.TimeoutExpired:
        pytest.fail('host B did not finish the scenarios in 400 s\n' + launch.log('host-b'))
    assert rc == 0, launch.log('host-b') + launch.log('host-a')
    assert host_a.poll() is None, 'host A stopped early\n' + launch.log('host-a')

    got = [result_from_dict(json.loads(line)) for line in results.read_text().splitlines() if line]
    expected = _inprocess(SMOKE, SEED)
    assert len(got) == len(expected) == 4
    assert [r.to_dict() for r in got] == [r.to_dict() for r in expected]

    # the ring crossed the veth: per episode A sends the structure view, the step-0 flags and
    # the start_episode answer, per move a move_result and sensor_flags; B sends every move
    after = {h.ns: h.counters() for h in (a, b)}
    moves, eps = sum(r.moves for r in got), len(got)
    sent_a = after[a.ns]['tx_packets'] - before[a.ns]['tx_packets']
    sent_b = after[b.ns]['tx_packets'] - before[b.ns]['tx_packets']
    assert sent_a >= 3 * eps + 2 * moves, (sent_a, moves)
    assert sent_b >= eps + moves, (sent_b, moves)
    assert after[b.ns]['rx_packets'] - before[b.ns]['rx_packets'] >= 3 * eps + 2 * moves


def test_without_static_peers_the_hosts_do_not_find_each_other(
    two_hosts, launch, ros_env, tmp_path
):
    """Negative control: LOCALHOST discovery alone stays on each host; the planner gives up."""
    a, b = two_hosts
    results = tmp_path / 'results.jsonl'
    params = _params(tmp_path / 'params.yaml', results, {'startup_timeout': 10.0})
    launch.bringup(a, _host_env(ros_env, None), 'world,vision', params, 'host-a')
    host_b = launch.bringup(b, _host_env(ros_env, None), 'planner,recognizer', params, 'host-b')
    try:
        rc = host_b.wait(300)
    except subprocess.TimeoutExpired:
        pytest.fail('the planner on host B did not give up\n' + launch.log('host-b'))
    log = launch.log('host-b')
    assert rc == 1, log
    assert 'gave up' in log, log
    assert 'world service start_episode' in log.split('gave up', 1)[1].splitlines()[0], log
    assert not results.exists() or results.read_text().strip() == ''
