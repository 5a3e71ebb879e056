# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The node graph as separate processes over Fast DDS (issue 5), no mocks.

One recorded graph run of the smoke scenarios (module fixture) serves the
equality test, the bag read-back tests and the replay test; the other tests
start their own nodes. Every test runs on its own ROS_DOMAIN_ID with
localhost-only discovery, and every child process is stopped in teardown.
"""

from __future__ import annotations

from collections import Counter
import os
from pathlib import Path
import signal
import sys
import threading
import time

import numpy as np
import pytest
from ros_helpers import lease_domain, PARAMS_FILE, ros_environment, RosClient, SMOKE
import yaml

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SEED = 11
TOPICS = ['map', 'goal', 'pose', 'episode_event', 'move_result', 'sensor_flags', 'structure_view',
          'move', 'action_plan', 'path', 'episode_result', 'recognition']


def inprocess(scenarios_file: Path, seed: int):
    """
    Return the in-process reference with the nodes' declared defaults.

    The reference: the same core objects, in-process, with the nodes' declared defaults
    (config/artplan.yaml, as experiment.core_params reads it).
    """
    from artplan_ros.core.engine import run_scenarios
    from artplan_ros.core.experience import Experience
    from artplan_ros.core.planner import Planner
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.core.vision import VisionSensor
    from artplan_ros.experiment import core_params

    p = core_params()
    return run_scenarios(
        load_scenarios(scenarios_file),
        Planner(seed, **p.get('planner', {})),
        Experience(**p.get('recognizer', {})),
        VisionSensor(**p.get('vision', {})),
    )


@pytest.fixture(scope='module')
def recorded(tmp_path_factory):
    """One graph run of the smoke file with the recorder: (results, out_dir, bag path)."""
    from artplan_ros.graph import run_graph

    domain, handle = lease_domain()
    out = tmp_path_factory.mktemp('graph')
    try:
        # the root namespace (not the run's own /artplan/<run id>), so the bag's topics are
        # /map, ...
        results = run_graph(
            SMOKE,
            seed=SEED,
            out_dir=out,
            bag=True,
            run_name='smoke',
            namespace='/',
            env=ros_environment(domain),
            timeout=150,
        )
    finally:
        handle.close()
    return results, out, out / 'bags' / 'smoke'


def _dicts(results):
    return [r.to_dict() for r in results]


def test_graph_results_equal_inprocess(recorded):
    results, out, _ = recorded
    expected = inprocess(SMOKE, SEED)
    assert len(results) == len(expected) == 4
    assert _dicts(results) == _dicts(expected)
    assert (out / 'logs' / 'planner.log').exists()


def _expected_counts(results) -> dict[str, int]:
    eps = len(results)
    moves = sum(r.moves for r in results)
    return {
        'map': eps,
        'goal': eps,
        'pose': eps + moves,
        'episode_event': 2 * eps,
        'move_result': moves,
        'sensor_flags': eps + moves,
        'structure_view': eps,
        'move': moves,
        'action_plan': eps,
        'path': eps,
        'episode_result': eps,
        'recognition': eps,
    }


def test_bag_reads_back_with_rosbags(recorded):
    from artplan_ros.nodes.common import TOPIC_BY_NAME
    from artplan_ros.nodes.recorder import make_typestore
    from rosbags.rosbag2 import Reader

    results, _, bag = recorded
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['storage_identifier'] == 'mcap'
    assert meta['version'] == 9
    assert all(f.endswith('.mcap') for f in meta['relative_file_paths'])
    qos = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
           for t in meta['topics_with_message_count']}
    assert qos['/map'][0]['durability'] == 'transient_local'
    assert qos['/map'][0]['reliability'] == 'reliable' and qos['/map'][0]['depth'] == 1
    assert qos['/move'][0]['durability'] == 'volatile'
    for name in TOPICS:
        assert qos['/' + name][0]['depth'] == TOPIC_BY_NAME[name].qos.depth

    store = make_typestore()
    counts: Counter = Counter()
    decoded: dict[str, list] = {}
    with Reader(bag) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        for c in reader.connections:        # the kept definitions (message_definitions)
            assert c.msgdef.data == store.generate_msgdef(c.msgtype, ros_version=2)[0]
            assert c.digest == store.hash_rihs01(c.msgtype)
        for conn, _t, raw in reader.messages():
            counts[conn.topic] += 1
            decoded.setdefault(conn.topic, []).append(store.deserialize_cdr(raw, conn.msgtype))
    assert types == {'/' + n: TOPIC_BY_NAME[n].type for n in TOPICS}
    assert dict(counts) == {'/' + k: v for k, v in _expected_counts(results).items()}
    got = [(m.index, m.scenario, m.path_length, m.moves, m.class_id)
           for m in decoded['/episode_result']]
    assert got == [(r.index, r.scenario, r.path_length, r.moves, r.class_id) for r in results]
    grid = decoded['/map'][0]
    assert (grid.info.height, grid.info.width) == (7, 7)


def test_bag_reads_back_with_mcap_independently(recorded):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    results, _, bag = recorded
    files = list(bag.glob('*.mcap'))
    assert len(files) == 1
    counts: Counter = Counter()
    schemas = {}
    with files[0].open('rb') as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None                       # closed cleanly: summary section written
        for schema, channel, _message, decoded in reader.iter_decoded_messages():
            counts[channel.topic] += 1
            schemas[channel.topic] = schema.name
            if channel.topic == '/sensor_flags':
                assert decoded.far_range >= decoded.near_range >= 1
            if channel.topic == '/episode_result':
                assert decoded.scenario.startswith('smoke_')
        assert all(ch.message_encoding == 'cdr' for ch in summary.channels.values())
        assert {s.encoding for s in summary.schemas.values()} == {'ros2msg'}
    assert dict(counts) == {'/' + k: v for k, v in _expected_counts(results).items()}
    assert schemas['/map'] == 'nav_msgs/msg/OccupancyGrid'
    assert schemas['/move'] == 'artplan_msgs/msg/Move'


def test_replay_delivers_the_same_messages_in_order(recorded, procs, ros):
    from artplan_ros.nodes.common import TOPIC_BY_NAME
    from artplan_ros.nodes.common import msg_class
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rosbags.rosbag2 import Reader

    _, _, bag = recorded
    with Reader(bag) as reader:
        want: dict[str, list[bytes]] = {}
        order = []
        for conn, _t, raw in reader.messages():
            want.setdefault(conn.topic, []).append(bytes(raw))
            order.append(conn.topic)
    got: dict[str, list[bytes]] = {t: [] for t in want}
    for t in want:
        spec = TOPIC_BY_NAME[t.lstrip('/')]
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
        ros.node.create_subscription(msg_class(spec.type), t, lambda m,
                                     t=t: got[t].append(m), qos, raw=True)
    rp = procs.node('replay', module='replay', args=(
        str(bag), '--rate', '1', '--wait-subscribers', '1'))
    total = sum(len(v) for v in want.values())
    assert ros.spin_until(lambda: sum(len(v) for v in got.values()) >= total, 60), rp.output()
    assert rp.wait(20) == 0, rp.output()
    for t in want:
        assert got[t] == want[t], t                       # same bytes, same order, per topic
    assert len(order) == total


def test_replay_refuses_missing_truncated_and_unknown_bags(recorded, tmp_path, ros_env):
    import shutil
    import subprocess

    _, _, bag = recorded

    def replay(path) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, '-m', 'artplan_ros.nodes.replay', str(path)],
            env=ros_env,
            capture_output=True,
            text=True,
            timeout=60,
        )

    r = replay(tmp_path / 'nope')
    assert r.returncode == 2 and 'does not exist' in r.stderr
    cut = tmp_path / 'cut'
    shutil.copytree(bag, cut)
    mcap = next(cut.glob('*.mcap'))
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    r = replay(cut)
    assert r.returncode == 2 and ('truncated' in r.stderr or 'damaged' in r.stderr), r.stderr
    nometa = tmp_path / 'nometa'
    shutil.copytree(bag, nometa)
    (nometa / 'metadata.yaml').unlink()
    r = replay(nometa)
    assert r.returncode == 2 and 'metadata.yaml' in r.stderr
    unknown = tmp_path / 'unknown'
    shutil.copytree(bag, unknown)
    meta = (unknown / 'metadata.yaml').read_text().replace('artplan_msgs/msg/Move\n',
                                                           'nosuch_msgs/msg/Thing\n')
    (unknown / 'metadata.yaml').write_text(meta)
    r = replay(unknown)
    assert (
        r.returncode == 2 and 'nosuch_msgs/msg/Thing' in r.stderr and 'not installed' in r.stderr
    ), r.stderr


def test_late_joining_subscriber_gets_latched_map(procs, ros):
    from artplan_msgs.srv import StartEpisode
    from artplan_ros.convert import occupancy_to_grid
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.nodes.common import QOS_LATCHED
    from nav_msgs.msg import OccupancyGrid

    world = procs.node('world', '-p', f'scenario_file:={SMOKE}')
    cli = ros.node.create_client(StartEpisode, 'start_episode')
    resp = ros.call(cli, StartEpisode.Request(index=1), timeout=60)
    assert resp.ok and resp.count == 4 and resp.event.scenario == 'smoke_wall', world.output()
    time.sleep(0.5)                                       # published long before we subscribe
    maps = []
    ros.node.create_subscription(OccupancyGrid, 'map', maps.append, QOS_LATCHED)
    assert ros.spin_until(lambda: maps, 20), world.output()
    sc = load_scenarios(SMOKE)[1]
    assert np.array_equal(occupancy_to_grid(maps[0]), sc.grid.astype(np.uint8))
    assert maps[0].info.map_load_time == resp.event.header.stamp


def test_parameters_out_of_range_are_rejected_with_reason(procs, ros, ros_env):
    import subprocess

    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    def start(module, *ros_args):
        return subprocess.run([sys.executable, '-m', f'artplan_ros.nodes.{module}', '--ros-args',
                               '--params-file', str(PARAMS_FILE), *ros_args], env=ros_env,
                              capture_output=True, text=True, timeout=90)

    r = start('vision', '-p', 'near_range:=99')
    assert r.returncode == 2, r.stderr
    assert 'near_range' in r.stderr and 'out of range' in r.stderr and 'Traceback' not in r.stderr
    r = start('planner', '-p', 'small_step:=0')
    assert r.returncode == 2 and 'small_step' in r.stderr and 'out of range' in r.stderr, r.stderr
    r = start('recognizer', '-p', 'rho:=1.5')
    assert r.returncode == 2 and 'rho' in r.stderr and 'out of range' in r.stderr, r.stderr
    r = start('planner', '-p', 'step_timeout:=3')           # an integer for a double parameter
    assert (
        r.returncode == 2 and 'step_timeout' in r.stderr and 'Traceback' not in r.stderr
    ), r.stderr

    world = procs.node('world', '--params-file', str(PARAMS_FILE), '-p', f'scenario_file:={SMOKE}')
    cli = ros.node.create_client(SetParameters, '/world/set_parameters')

    def set_param(name, value):
        kind = ParameterType.PARAMETER_DOUBLE if isinstance(
            value, float) else ParameterType.PARAMETER_INTEGER
        pv = ParameterValue(type=kind, double_value=value) if isinstance(value, float) \
            else ParameterValue(type=kind, integer_value=value)
        return ros.call(
            cli, SetParameters.Request(parameters=[Parameter(name=name, value=pv)]), 60
        ).results[0]

    res = set_param('max_move_distance', 0)
    assert not res.successful and 'out of range' in res.reason.lower(), res.reason
    res = set_param('resolution', -2.0)
    assert not res.successful and 'out of range' in res.reason.lower(), res.reason
    res = set_param('resolution', 2.0)                       # in range, but fixed once started
    assert not res.successful and 'fixed once the node has started' in res.reason, res.reason
    assert world.popen.poll() is None, world.output()


def test_two_namespaced_graphs_on_one_domain_do_not_cross_talk(tmp_path, ros_env):
    from artplan_ros.core.scenarios import dump_scenarios, load_scenarios
    from artplan_ros.graph import run_graph

    other = tmp_path / 'reversed.yaml'
    other.write_text(dump_scenarios(list(reversed(load_scenarios(SMOKE)))))
    runs = {'/robot1': (SMOKE, 5), '/robot2': (other, 6)}
    out: dict = {}

    def go(ns, path, seed):
        try:
            out[ns] = run_graph(path, seed=seed, out_dir=tmp_path / ns.strip('/'), namespace=ns,
                                env=ros_env, timeout=150)
        except Exception as exc:  # noqa: BLE001 - reported below
            out[ns] = exc

    threads = [threading.Thread(target=go, args=(ns, p, s)) for ns, (p, s) in runs.items()]
    for t in threads:
        t.start()
    for t in threads:
        t.join(200)
    for ns, (path, seed) in runs.items():
        assert not isinstance(out[ns], Exception), out[ns]
        assert _dicts(out[ns]) == _dicts(inprocess(path, seed)), ns
        log = (tmp_path / ns.strip('/') / 'logs' / 'planner.log').read_text()
        # No message of the other graph arrived. A planner that had to re-send a
        # move (a loaded machine) legitimately drops the late duplicate answer, so
        # drops only count where it never re-sent.
        if 're-sending the move' not in log and 'restarting the episode' not in log:
            assert 'dropped' not in log, log


def _children(pid: int) -> list[int]:
    """Return the pids of the live child processes of `pid` (from /proc)."""
    out = []
    for d in Path('/proc').iterdir():
        if d.name.isdigit():
            try:
                stat = (d / 'stat').read_text()
            except OSError:
                continue
            if int(stat.rsplit(')', 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


def _wait_nodes(ros: RosClient, names: set[str], timeout: float) -> bool:
    return ros.spin_until(lambda: names <= ros.node_names(), timeout)


def test_sigint_and_sigterm_stop_every_node_with_exit_0(procs, ros, tmp_path):
    results = tmp_path / 'results.jsonl'
    common = ('--params-file', str(PARAMS_FILE))
    nodes = {
        'world': procs.node('world', *common, '-p', f'scenario_file:={SMOKE}'),
        'vision': procs.node('vision', *common),
        'recognizer': procs.node('recognizer', *common),
        'planner': procs.node('planner', *common, '-p', 'exit_when_done:=false', '-p', 'seed:=3',
                              '-p', f'results_file:={results}'),
        'recorder': procs.node('recorder', *common, '-p', f"bag_dir:={tmp_path / 'bags'}",
                               '-p', 'run_name:=sig'),
    }
    assert _wait_nodes(ros, set(nodes), 90), {n: p.output()[-500:] for n, p in nodes.items()}
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and not (
        results.exists() and len(results.read_text().splitlines()) == 4
    ):
        time.sleep(0.2)
    assert len(results.read_text().splitlines()) == 4, nodes['planner'].output()
    sigs = {'world': signal.SIGINT, 'vision': signal.SIGTERM, 'recognizer': signal.SIGINT,
            'planner': signal.SIGTERM, 'recorder': signal.SIGINT}
    for name, p in nodes.items():
        p.signal(sigs[name])
    for name, p in nodes.items():
        assert p.wait(20) == 0, f'{name} ({sigs[name].name}): {p.output()[-800:]}'
    assert (tmp_path / 'bags' / 'sig' / 'metadata.yaml').exists()   # the recorder closed its bag


def _cold_recognizer(procs, tmp_path):
    """Start a recognizer whose kernels compile cold; (its process, its start-up trace)."""
    trace = tmp_path / 'trace.txt'
    env = dict(procs.env, NUMBA_CACHE_DIR=str(tmp_path / 'numba-cache'),   # empty: a cold compile
               ARTPLAN_STARTUP_TRACE=str(trace))
    p = procs.start('recognizer', [sys.executable, '-m', 'artplan_ros.nodes.recognizer',
                                   '--ros-args', '--params-file', str(PARAMS_FILE)], env=env)
    return p, trace


def _wait_warm_up_start(p, trace) -> None:
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (
            trace.exists() and 'warm-up-start' in trace.read_text()):
        time.sleep(0.05)
    assert 'warm-up-start' in trace.read_text(), p.output()


def test_recognizer_stopped_while_its_kernels_compile_exits_at_once(procs, ros, tmp_path):
    """A stop during a cold numba compile (seconds under load) is not held until LLVM is done."""
    p, trace = _cold_recognizer(procs, tmp_path)
    _wait_warm_up_start(p, trace)
    p.signal(signal.SIGINT)
    assert p.wait(4.0) == 0, p.output()      # bringup's stop timeout is 5 s
    assert 'warm-up-done' not in trace.read_text(), 'the compile ended first: nothing was tested'


@pytest.mark.parametrize('delay', [1.0, 2.0, 3.0])
def test_recognizer_stopped_in_the_middle_of_a_compile_exits_0(procs, ros, tmp_path, delay):
    """Seconds into a cold compile (LLVM at work): exit 0 at once, no abort, no compile left."""
    p, trace = _cold_recognizer(procs, tmp_path)
    _wait_warm_up_start(p, trace)
    time.sleep(delay)
    compiler = _children(p.pid)
    assert len(compiler) == 1, 'no compile of its own process'     # core/warm_kernels.py
    p.signal(signal.SIGINT)
    assert p.wait(4.0) == 0, p.output()
    assert 'warm-up-done' not in trace.read_text(), 'the compile ended first: nothing was tested'
    assert not Path(f'/proc/{compiler[0]}').exists(), 'the compile outlived its node'


def test_a_held_network_answers_in_numpy_though_the_kernels_are_loaded():
    """_hold_numpy: 'numpy' while the warm-up runs, 'auto' (the kernels, once loaded) after."""
    from types import SimpleNamespace

    from artplan_ros.core import art_numpy, jit
    from artplan_ros.core.art import ShadowedART
    from artplan_ros.nodes.recognizer import _hold_numpy

    loaded = ShadowedART()
    loaded.backend = 'numba'
    for x in (np.eye(6, dtype=np.uint8), np.ones((6, 6), dtype=np.uint8)):
        loaded.learn(x)                     # the 2nd sample in a kernel (the 1st in numpy)
    assert jit.loaded()
    exp = SimpleNamespace(art=ShadowedART())
    exp.art.learn(np.eye(6, dtype=np.uint8))
    assert not art_numpy.uses_numpy(exp.art, 1)              # 'auto' with numba loaded
    _hold_numpy(exp, True)
    assert art_numpy.uses_numpy(exp.art, 1) and art_numpy.uses_numpy(exp.art, 500)
    _hold_numpy(exp, False)
    assert exp.art.backend == 'auto' and not art_numpy.uses_numpy(exp.art, 1)


def test_recognizer_answers_right_while_its_kernels_compile(procs, ros, tmp_path):
    """
    A classify beside the warm-up's cold compile (answered by the held numpy backend) is right.

    The same view again is recognised as the class the first answer made. That it does not
    wait for the compile is a latency, not asserted here (no timed assertions); the hold
    itself is test_a_held_network_answers_in_numpy_though_the_kernels_are_loaded's.
    """
    from artplan_msgs.srv import Classify
    from artplan_ros.convert import grid_to_occupancy

    p, trace = _cold_recognizer(procs, tmp_path)
    classify = ros.node.create_client(Classify, 'classify')
    view = np.zeros((20, 20), dtype=np.uint8)
    view[8, 5:14] = 1

    def ask(robot):
        r = ros.call(classify, Classify.Request(episode=1, robot=robot,
                                                view=grid_to_occupancy(view), learn=True), 90)
        assert r.ok, (r.error, p.output()[-2000:])
        return r.recognition

    first = ask('r1')                         # an empty network: no kernel needed
    _wait_warm_up_start(p, trace)
    time.sleep(1.5)                           # numba imported (0.2 s), compiling (15 s and more)
    second = ask('r2')                        # the same view: recognised, while numba compiles
    assert 'warm-up-done' not in trace.read_text(), 'the compile ended first: nothing was tested'
    assert not second.new_class and second.class_id == first.class_id
    p.signal(signal.SIGINT)
    assert p.wait(10.0) == 0, p.output()


@pytest.mark.parametrize(
    'sig,to_group', [(signal.SIGINT, False), (signal.SIGTERM, False), (signal.SIGINT, True)])
def test_bringup_forwards_signals_and_exits_0(procs, ros, tmp_path, sig, to_group):
    """`to_group`: the signal goes to bringup's whole process group, as a terminal's Ctrl-C."""
    b = procs.start('bringup', [sys.executable, '-m', 'artplan_ros.nodes.bringup', '--log-dir',
                                str(tmp_path / 'logs'), '--params-file', str(PARAMS_FILE), '-p',
                                f'scenario_file:={SMOKE}', '-p', 'exit_when_done:=false'])
    assert _wait_nodes(ros, {'world', 'vision', 'planner', 'recognizer'}, 90), b.output()
    children = _children(b.pid)
    assert len(children) == 4, children
    time.sleep(1.0)
    if to_group:
        os.killpg(b.pid, sig)               # procs.start made bringup a process group leader
    else:
        b.signal(sig)
    assert b.wait(30) == 0, b.output()
    assert f'stopped (signal {sig.name})' in b.output(), b.output()
    # the node processes are gone (bringup reaped them): checked on the processes, not through
    # DDS discovery, whose view of a vanished participant lags on a loaded machine
    assert not [pid for pid in children if Path(f'/proc/{pid}').exists()], children
    for name in ('world', 'vision', 'planner', 'recognizer'):
        log = (tmp_path / 'logs' / f'{name}.log').read_text()
        assert 'Traceback' not in log and 'leaving anyway' not in log, log   # left in turn


def test_bringup_reports_a_crashed_child_by_name(procs, ros, tmp_path):
    b = procs.start('bringup', [sys.executable, '-m', 'artplan_ros.nodes.bringup', '--log-dir',
                                str(tmp_path / 'logs'), '--params-file', str(PARAMS_FILE), '-p',
                                f'scenario_file:={SMOKE}', '-p', 'exit_when_done:=false'])
    assert _wait_nodes(ros, {'world', 'vision', 'planner', 'recognizer'}, 90), b.output()
    pid = int(next(line.split()[1] for line in os.popen(f'ps -ww -o ppid=,pid=,args= --ppid '
                                                        f'{b.pid}')
                   if 'artplan_ros.nodes.vision' in line))
    os.kill(pid, signal.SIGKILL)
    assert b.wait(30) == 1, b.output()
    assert "node 'vision' crashed (exit code -9)" in b.output()
