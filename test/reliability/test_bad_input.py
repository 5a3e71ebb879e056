# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Every bad input of issue 8 point 2: one clear error, the node serves on, knowledge intact.

One isolated ROS domain for the module; a recognizer with a knowledge file runs
throughout, and every test ends by checking that it still answers and that its
knowledge file is byte-for-byte what it was.
"""

from __future__ import annotations

import itertools
import math
import shutil

from artplan_ros.core.generator import generate_smoke_set
from artplan_ros.core.persistence import save_knowledge
from artplan_ros.core.scenarios import dump_scenarios
import pytest
from rel_helpers import NodeProc, Probe

pytestmark = [pytest.mark.ros, pytest.mark.slow]
_EPISODES = itertools.count(1000)


@pytest.fixture(scope='module')
def domain(tmp_path_factory):
    """Take an own ROS_DOMAIN_ID for the module, localhost discovery, in this process too."""
    from conftest import allocate_domain_id
    dom, handle = allocate_domain_id()
    mp = pytest.MonkeyPatch()
    for k, v in {'ROS_DOMAIN_ID': str(dom), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
                 'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp', 'PYTHONUNBUFFERED': '1'}.items():
        mp.setenv(k, v)
    yield tmp_path_factory.mktemp('bad-input')
    mp.undo()
    handle.close()


@pytest.fixture(scope='module')
def world_files(domain):
    """Return a good scenario file (the smoke set) and a trained knowledge file."""
    from knowledge_helpers import trained_experience
    scen = domain / 'smoke.yaml'
    scen.write_text(dump_scenarios(generate_smoke_set()), encoding='utf-8')
    know = domain / 'robot.knowledge.json'
    save_knowledge(know, trained_experience(episodes=4))
    return scen, know


@pytest.fixture(scope='module')
def probe(domain):
    p = Probe()
    yield p
    p.close()


@pytest.fixture(scope='module')
def recognizer(domain, world_files):
    _, know = world_files
    node = NodeProc('recognizer', domain, {'knowledge_file': str(know)})
    node.wait_log('loaded knowledge from', timeout=120)
    yield node
    node.stop()


@pytest.fixture
def intact(recognizer, world_files, probe):
    """Yield; then check the recognizer answers a valid classify and its file is unchanged."""
    _, know = world_files
    before = know.read_bytes()
    yield
    resp = _classify(probe, _valid_view_msg(), episode=next(_EPISODES))
    assert resp.ok, resp.error
    assert know.read_bytes() == before, 'the knowledge file changed'
    assert recognizer.proc.poll() is None, 'the recognizer died'


# --- messages ----------------------------------------------------------------------------

def _grid_msg(width, height, data=None, resolution=1.0, stamp_ns=0):
    from array import array

    from builtin_interfaces.msg import Time
    from nav_msgs.msg import OccupancyGrid
    m = OccupancyGrid()
    m.info.width, m.info.height = width, height
    m.info.resolution = resolution
    m.info.map_load_time = Time(sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)
    m.data = array('b', [0] * (width * height) if data is None else data)
    return m


def _valid_view_msg():
    from artplan_ros.convert import grid_to_occupancy
    from artplan_ros.core.vision import VisionSensor
    sc = generate_smoke_set()[0]
    return grid_to_occupancy(VisionSensor().structure_view(sc.grid, sc.start))


def _classify(probe, view, episode, robot='probe'):
    from artplan_msgs.srv import Classify
    req = Classify.Request(episode=episode, robot=robot, view=view, learn=False)
    return probe.call(Classify, 'classify', req)


#: the OccupancyGrid cases: (id, message factory, words the error must contain)
BAD_GRIDS = [
    ('data-length', lambda: _grid_msg(10, 10, [0] * 99),
     'data has 99 cells, width x height is 10 x 10 = 100'),
    ('zero-size', lambda: _grid_msg(0, 0, []), 'occupancy grid is empty (0 x 0)'),
    ('huge', lambda: _grid_msg(1100, 30), 'occupancy grid 1100 x 30 exceeds the limit of 1024 '
                                          'cells a side'),
    ('values', lambda: _grid_msg(10, 10, [0] * 50 + [120] + [-7] + [0] * 48),
     'values must be -1..100, found -7..120'),
    ('nan-resolution', lambda: _grid_msg(10, 10, resolution=math.nan),
     'resolution must be a positive finite number'),
]


@pytest.mark.parametrize('case,make,words', BAD_GRIDS, ids=[c[0] for c in BAD_GRIDS])
def test_bad_occupancy_grid_in_classify(case, make, words, probe, recognizer, intact):
    """The recognizer refuses a bad structure view with the reason and keeps serving."""
    mark = len(recognizer.text())
    episode = 100 + [c[0] for c in BAD_GRIDS].index(case)
    resp = _classify(probe, make(), episode=episode)
    assert not resp.ok and words in resp.error, resp.error
    line = recognizer.wait_log(f"rejected classify (robot 'probe', episode {episode})", after=mark)
    assert words in line, line


@pytest.fixture(scope='module')
def vision(domain):
    node = NodeProc('vision', domain)
    yield node
    node.stop()


@pytest.mark.parametrize('case,make,words', BAD_GRIDS, ids=[c[0] for c in BAD_GRIDS])
def test_bad_occupancy_grid_on_the_map_topic(case, make, words, vision, probe, intact):
    """The vision node logs the bad map and then serves the next valid episode."""
    from artplan_msgs.msg import EpisodeEvent, SensorFlags
    from artplan_ros.convert import grid_to_occupancy
    from artplan_ros.nodes.common import QOS_LATCHED, QOS_STEP
    from builtin_interfaces.msg import Time
    from nav_msgs.msg import OccupancyGrid
    mark = len(vision.text())
    n = [c[0] for c in BAD_GRIDS].index(case)
    map_pub = probe.node.create_publisher(OccupancyGrid, 'map', QOS_LATCHED)
    ev_pub = probe.node.create_publisher(EpisodeEvent, 'episode_event', QOS_LATCHED)
    flags = []
    sub = probe.node.create_subscription(SensorFlags, 'sensor_flags', flags.append, QOS_STEP)
    try:
        probe.wait_matched(map_pub, 120)
        map_pub.publish(make())
        assert words in vision.wait_log(words, after=mark)
        assert 'rejected map: ' in vision.wait_log(words, after=mark)
        # still serving: a valid map + START event gives the step-0 sensor flags
        sc = generate_smoke_set()[n % len(generate_smoke_set())]
        stamp = Time(sec=7 + n, nanosec=0)
        map_pub.publish(grid_to_occupancy(sc.grid, stamp=stamp))
        ev = EpisodeEvent(event=EpisodeEvent.START, episode=30 + n, scenario=sc.name,
                          start_row=sc.start[0], start_col=sc.start[1], goal_row=sc.goal[0],
                          goal_col=sc.goal[1], rows=sc.grid.shape[0], cols=sc.grid.shape[1])
        ev.header.stamp = stamp
        ev_pub.publish(ev)
        assert probe.spin_until(
            lambda: any(f.episode == 30 + n and f.step == 0 for f in flags), 30
        ), vision.text()[mark:][-2000:]
        f = next(f for f in flags if f.episode == 30 + n)
        assert (f.row, f.col) == sc.start
        assert vision.proc.poll() is None
    finally:
        probe.node.destroy_subscription(sub)
        probe.node.destroy_publisher(map_pub)
        probe.node.destroy_publisher(ev_pub)


# --- world: moves, protocol order, parameters, scenario file ------------------------------

@pytest.fixture(scope='module')
def world_node(domain, world_files):
    scen, _ = world_files
    node = NodeProc('world', domain, {'scenario_file': str(scen)})
    yield node
    node.stop()


class _Logged:
    """A node's log seen from an offset (this test's lines only)."""

    def __init__(self, node):
        self.node, self.proc, self.mark = node, node.proc, len(node.text())

    def wait_log(self, needle, timeout=60.0):
        return self.node.wait_log(needle, timeout, after=self.mark)

    def text(self):
        return self.node.text()[self.mark:]


@pytest.fixture
def world(world_node, probe):
    """Yield the running world with episode 0 (re)started: (log, move publisher, results)."""
    from artplan_msgs.msg import Move, MoveResult
    from artplan_msgs.srv import StartEpisode
    from artplan_ros.nodes.common import QOS_STEP
    node = _Logged(world_node)
    results = []
    pub = probe.node.create_publisher(Move, 'move', QOS_STEP)
    sub = probe.node.create_subscription(MoveResult, 'move_result', results.append, QOS_STEP)
    try:
        resp = probe.call(StartEpisode, 'start_episode',
                          StartEpisode.Request(index=0), timeout=120)
        assert resp.ok, resp.error
        probe.wait_matched(pub)
        yield node, pub, results
    finally:
        probe.node.destroy_publisher(pub)
        probe.node.destroy_subscription(sub)


def _move(episode, step, direction, distance):
    from artplan_msgs.msg import Move
    return Move(episode=episode, step=step, direction=direction, distance=distance)


def _valid_move_answered(probe, world):
    """Tell whether a valid step-1 move gets its move_result: the world still serves."""
    node, pub, results = world
    pub.publish(_move(0, 1, 0, 1))
    assert probe.spin_until(lambda: any(r.step == 1 and r.episode == 0 for r in results), 30), \
        node.text()[-2000:]
    assert node.proc.poll() is None


def test_move_with_unknown_direction(probe, world, intact):
    node, pub, results = world
    pub.publish(_move(0, 1, 7, 1))
    node.wait_log('rejected move: move direction 7 is unknown (0 forward, 1 backward, 2 left, 3 '
                  'right)')
    assert not results
    _valid_move_answered(probe, world)


@pytest.mark.parametrize('distance', [0, 300])
def test_move_with_out_of_range_distance(distance, probe, world, intact):
    node, pub, results = world
    pub.publish(_move(0, 1, 0, distance))
    node.wait_log(f'rejected move: move distance {distance} is out of range 1..256')
    assert not results
    _valid_move_answered(probe, world)


def test_moves_out_of_protocol_order(probe, world, intact):
    """A move that skips steps or names another episode is dropped with the reason."""
    node, pub, results = world
    pub.publish(_move(0, 5, 0, 1))
    node.wait_log('dropped out-of-order move (episode 0, step 5): expected step 1')
    pub.publish(_move(4, 1, 0, 1))
    node.wait_log('dropped move (episode 4, step 1): current episode is 0')
    assert not results
    _valid_move_answered(probe, world)


def test_commit_before_classify_is_refused(probe, recognizer, intact):
    """commit_episode for a class the network does not have (no classify came first)."""
    from artplan_msgs.srv import CommitEpisode
    req = CommitEpisode.Request(episode=1, robot='early', class_id=999, has_plan=False,
                                path_length=3, reached_goal=True)
    mark = len(recognizer.text())
    resp = probe.call(CommitEpisode, 'commit_episode', req)
    assert not resp.ok and 'class id 999 is unknown' in resp.error, resp.error
    recognizer.wait_log(
        after=mark, needle="rejected commit_episode (robot 'early', episode 1): class id 999 is "
                           'unknown')


def test_out_of_range_parameter_at_run_time(probe, world, recognizer, intact):
    """Check SetParameters out of the declared range is refused with a reason; node serves on."""
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    req = SetParameters.Request(
        parameters=[
            Parameter(
                name='max_move_distance',
                value=ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=0),
            )
        ]
    )
    resp = probe.call(SetParameters, '/world/set_parameters', req)
    r = resp.results[0]
    assert not r.successful and r.reason, r.reason
    req = SetParameters.Request(parameters=[Parameter(
        name='rho', value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=7.0))])
    r = probe.call(SetParameters, '/recognizer/set_parameters', req).results[0]
    assert not r.successful and r.reason, r.reason
    _valid_move_answered(probe, world)


@pytest.mark.parametrize('node_name,param,value,words', [
    ('vision', 'near_range', 0, "parameter 'near_range' rejected"),
    ('world', 'resolution', -1.0, "parameter 'resolution' rejected"),
    ('recognizer', 'rho', 1.5, "parameter 'rho' rejected"),
])
def test_out_of_range_parameter_at_start(
    node_name, param, value, words, domain, world_files, intact
):
    """A node given an out-of-range parameter exits 2 with one line naming it (no traceback)."""
    scen, know = world_files
    params = {param: value}
    if node_name == 'world':
        params['scenario_file'] = str(scen)
    if node_name == 'recognizer':
        params['knowledge_file'] = str(know)
    node = NodeProc(node_name, domain, params,
                    tag=f'-bad-{param}', ros_args=['-r', '__ns:=/badparam'])
    assert node.wait_exit(120) == 2, node.text()
    assert words in node.text() and 'Traceback' not in node.text(), node.text()


def test_malformed_scenario_file(domain, world_files, probe, intact):
    """The world refuses a ragged map with file, scenario and problem; a good file then serves."""
    from artplan_msgs.srv import StartEpisode
    bad = domain / 'ragged.yaml'
    bad.write_text(
        'scenarios:\n- name: broken\n  map: |\n    ..G..\n    ...\n    ..S..\n    .....\n    '
        '.....\n')
    node = NodeProc('world', domain, {'scenario_file': str(bad)}, tag='-ragged')
    assert node.wait_exit(120) == 2, node.text()
    assert (
        f"{bad}: scenario 'broken': ragged rows: row 1 has 3 cells, row 0 has 5" in node.text()
    ), node.text()
    assert 'Traceback' not in node.text()
    scen, _ = world_files
    good = NodeProc('world', domain, {'scenario_file': str(scen)}, tag='-after-ragged')
    try:
        resp = probe.call(StartEpisode, 'start_episode',
                          StartEpisode.Request(index=1), timeout=120)
        assert resp.ok and resp.count == len(generate_smoke_set()), resp.error
    finally:
        good.stop()


@pytest.mark.parametrize('damage', ['truncated', 'altered'])
def test_damaged_knowledge_file(damage, domain, world_files, probe, intact):
    """Check a recognizer refuses a truncated / altered knowledge file, naming it, unchanged."""
    _, know = world_files
    copy = domain / f'{damage}.knowledge.json'
    data = know.read_bytes()
    if damage == 'truncated':
        data = data[: len(data) // 2]
    else:  # one weight byte altered: still valid JSON, valid base64
        i = data.index(b'"base64": "') + 20
        data = data[:i] + (b'A' if data[i:i + 1] != b'A' else b'B') + data[i + 1:]
    copy.write_bytes(data)
    node = NodeProc('recognizer', domain, {'knowledge_file': str(copy)}, tag=f'-{damage}',
                    ros_args=['-r', '__ns:=/damaged'])
    assert node.wait_exit(120) == 2, node.text()
    words = (
        'not valid JSON (truncated or altered?)' if damage == 'truncated' else 'checksum mismatch'
    )
    assert f'cannot start the recognizer: {copy}: {words}' in node.text(), node.text()
    assert copy.read_bytes() == data, 'the refused file was modified'
    if damage == 'altered':
        return                  # the truncated case shows the restart with the good file
    # the same recognizer program with the good file serves in that namespace
    shutil.copy(know, domain / 'good-copy.json')
    good = NodeProc('recognizer', domain, {'knowledge_file': str(domain / 'good-copy.json')},
                    tag=f'-after-{damage}', ros_args=['-r', '__ns:=/damaged'])
    try:
        from artplan_msgs.srv import Classify
        resp = probe.call(
            Classify,
            '/damaged/classify',
            Classify.Request(episode=1, robot='r', view=_valid_view_msg(), learn=False),
            120,
        )
        assert resp.ok, resp.error
    finally:
        good.stop()


def _write_bag(path, count=20):
    """Write a real rosbag2 (MCAP) bag of `count` Recognition messages as the recorder does."""
    from artplan_msgs.msg import Recognition
    from artplan_ros.nodes.common import QOS_REPORT
    from artplan_ros.nodes.recorder import BAG_VERSION, make_typestore, qos_to_rosbags
    from rclpy.serialization import serialize_message
    from rosbags.rosbag2 import StoragePlugin, Writer
    w = Writer(path, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
    w.open()
    conn = w.add_connection(
        '/replayed/recognition',
        'artplan_msgs/msg/Recognition',
        typestore=make_typestore(),
        serialization_format='cdr',
        offered_qos_profiles=[qos_to_rosbags(QOS_REPORT)],
    )
    for i in range(count):
        w.write(conn, 10**9 + i * 10**6, serialize_message(Recognition(episode=i, class_id=i % 3)))
    w.close()


def test_truncated_bag_for_replay(domain, probe, intact):
    """Check replay refuses a truncated bag (one line, exit 2); the intact bag replays in full."""
    from artplan_msgs.msg import Recognition
    from artplan_ros.nodes.common import QOS_REPORT
    bag = domain / 'bag-good'
    _write_bag(bag)
    cut = domain / 'bag-cut'
    shutil.copytree(bag, cut)
    mcap = next(cut.glob('*.mcap'))
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    node = NodeProc('replay', domain, args=[str(cut), '--rate', '0'], tag='-cut')
    assert node.wait_exit(120) == 2, node.text()
    assert f'bag {cut}' in node.text() and (
        'truncated' in node.text() or 'cannot be opened' in node.text()
    ), node.text()
    assert 'Traceback' not in node.text()
    got = probe.subscribe(Recognition, '/replayed/recognition', QOS_REPORT)
    ok = NodeProc('replay', domain, args=[str(bag), '--rate',
                  '0', '--wait-subscribers', '1'], tag='-good')
    try:
        assert probe.spin_until(lambda: len(got) == 20, 120), ok.text()
        assert [m.episode for m in got] == list(range(20))
        assert ok.wait_exit(60) == 0, ok.text()
    finally:
        ok.stop()
