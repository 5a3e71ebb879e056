# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Issue 15 over the real graph: nav2 map files, map_source:=topic, the navigate action, goal_pose.

Real rclpy nodes over Fast DDS on the test's own ROS_DOMAIN_ID; the map files are
written by the tests; every process is stopped in teardown.
"""

from __future__ import annotations

import time

from map_helpers import corner_xy, walls_grid, write_nav2_map
import numpy as np
import pytest
from ros_helpers import lease_domain, ros_environment

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def _map_scenarios(tmp_path, side=384, res=0.05, origin=(-3.0, 4.0)):
    write_nav2_map(tmp_path / 'maps', walls_grid(side, seed=5), 'big', res, origin)
    sw, se, ne = (corner_xy(side, res, origin, c) for c in ('sw', 'se', 'ne'))
    f = tmp_path / 'big.yaml'
    f.write_text('scenarios:\n'
                 f'- name: east\n  map_file: maps/big.yaml\n  start: {sw}\n  goal: {se}\n'
                 f'- name: south\n  map_file: maps/big.yaml\n  start: {ne}\n  goal: {sw}\n')
    return f


def test_384_map_file_graph_equals_inprocess(tmp_path):
    """A 384x384 nav2 map file: the graph's episodes equal the in-process engine's."""
    from artplan_ros.core.engine import run_scenarios
    from artplan_ros.core.experience import Experience
    from artplan_ros.core.planner import Planner
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.core.vision import VisionSensor
    from artplan_ros.graph import run_graph

    f = _map_scenarios(tmp_path)
    scen = load_scenarios(f)
    assert [s.frame.heading for s in scen] == [1, 2] and scen[0].grid.shape == (384, 384)
    from artplan_ros.experiment import core_params

    p = core_params()                   # the nodes' declared defaults (config/artplan.yaml)
    ref = run_scenarios(
        scen,
        Planner(4, **p.get('planner', {})),
        Experience(**p.get('recognizer', {})),
        VisionSensor(**p.get('vision', {})),
    )
    domain, handle = lease_domain()
    try:
        got = run_graph(
            f,
            seed=4,
            out_dir=tmp_path / 'out',
            env=ros_environment(domain),
            timeout=300,
            bag=True,
            run_name='maps',
        )
    finally:
        handle.close()
    assert [r.to_dict() for r in got] == [r.to_dict() for r in ref]
    assert any(r.reached_goal for r in ref)

    # the published map keeps the file's resolution and origin; poses are metres in frame map
    from artplan_ros.nodes.recorder import make_typestore
    from rosbags.rosbag2 import Reader
    store, decoded = make_typestore(), {}
    with Reader(tmp_path / 'out' / 'bags' / 'maps') as reader:
        for conn, _t, raw in reader.messages():
            name = '/' + conn.topic.rsplit('/', 1)[-1]       # the run's namespace left off
            decoded.setdefault(name, []).append(store.deserialize_cdr(raw, conn.msgtype))
    m = decoded['/map'][0]
    assert (m.info.width, m.info.height) == (384, 384)
    assert m.info.resolution == pytest.approx(0.05)          # float32 in MapMetaData
    assert (m.info.origin.position.x, m.info.origin.position.y) == (-3.0, 4.0)
    want = scen[0]
    from artplan_ros.core.mapfile import load_map_file
    cells = np.asarray(m.data, dtype=np.int16).reshape(384, 384)[::-1] == 100
    assert np.array_equal(cells, load_map_file(tmp_path / 'maps' / 'big.yaml').grid)
    sw, se = (corner_xy(384, 0.05, (-3.0, 4.0), c) for c in ('sw', 'se'))
    for topic, xy in (('/goal', se), ('/pose', sw)):
        p = decoded[topic][0]
        assert p.header.frame_id == 'map'
        assert (p.pose.position.x, p.pose.position.y) == pytest.approx(tuple(xy))
    q = decoded['/pose'][0].pose.orientation          # facing east (yaw 0) on the first episode
    assert (q.z, q.w) == pytest.approx((0.0, 1.0)) and want.frame.heading == 1
    ev = decoded['/episode_event'][0]
    assert (ev.heading, ev.resolution, ev.origin_x, ev.origin_y) == (1, 0.05, -3.0, 4.0)


# --- map_source:=topic, the navigate action and goal_pose ----------------------------

SIDE, RES, ORIGIN = 120, 0.1, (-2.0, -3.0)


def _external_map():
    """Return an OccupancyGrid as map_server publishes it: a wall and an unknown (-1) block."""
    from nav_msgs.msg import OccupancyGrid

    g = np.zeros((SIDE, SIDE), np.int8)          # row 0 = top (largest y)
    g[60, 10:100] = 100
    g[20:30, 80:90] = -1
    msg = OccupancyGrid()
    msg.header.frame_id = 'map'
    msg.info.resolution = RES
    msg.info.width = msg.info.height = SIDE
    msg.info.origin.position.x, msg.info.origin.position.y = ORIGIN
    msg.info.origin.orientation.w = 1.0
    msg.info.map_load_time.sec = 7
    msg.data = g[::-1].flatten().tolist()
    return msg


def _xy(row, col):
    return ORIGIN[0] + (col + 0.5) * RES, ORIGIN[1] + (SIDE - 1 - row + 0.5) * RES


def _pose(x, y, frame='map'):
    from geometry_msgs.msg import PoseStamped
    p = PoseStamped()
    p.header.frame_id = frame
    p.pose.position.x, p.pose.position.y = float(x), float(y)
    p.pose.orientation.w = 1.0
    return p


@pytest.fixture
def goal_graph(procs, ros, tmp_path):
    """Start world (map_source topic), vision, recognizer, planner (serve_goals), map publisher."""
    from artplan_ros.nodes.common import QOS_LATCHED
    from nav_msgs.msg import OccupancyGrid

    pub = ros.node.create_publisher(OccupancyGrid, 'map', QOS_LATCHED)
    pub.publish(_external_map())
    sx, sy = _xy(SIDE - 2, 1)
    world = procs.node('world', '-p', 'map_source:=topic', '-p', f'start_x:={sx}',
                       '-p', f'start_y:={sy}')
    procs.node('vision')
    procs.node('recognizer')
    results = tmp_path / 'results.jsonl'
    procs.node('planner', '-p', 'serve_goals:=true', '-p',
               'seed:=3', '-p', f'results_file:={results}')
    # a goal before the world has the map is aborted with that reason (a test of its own
    # would need one); here the goals wait until the world logs the map it took
    assert ros.spin_until(lambda: 'map from topic:' in world.output(), 90), world.output()
    return ros, pub, results


def _send(ros, client, pose, feedback):
    fut = client.send_goal_async(_goal(pose), feedback_callback=feedback)
    assert ros.spin_until(fut.done, 60), 'no answer to the goal request'
    return fut.result()


def _goal(pose):
    from artplan_msgs.action import Navigate
    return Navigate.Goal(pose=pose)


def _answered(ros, ask, timeout=90, resend_after=8.0):
    """Ask (`ask()` returns a future) until one is answered: Fast DDS can drop a first answer."""
    sent, deadline = [], time.monotonic() + timeout
    while time.monotonic() < deadline:
        sent.append(ask())
        if ros.spin_until(lambda: any(f.done() for f in sent), resend_after):
            return next(f for f in sent if f.done()).result()
    raise AssertionError(f'no answer in {timeout} s ({len(sent)} requests)')


def _result(ros, handle, timeout=120):
    fut = handle.get_result_async()
    assert ros.spin_until(fut.done, timeout), 'no result'
    return fut.result()


def test_topic_map_action_preempt_cancel_goal_pose(goal_graph):
    from action_msgs.msg import GoalStatus
    from artplan_msgs.action import Navigate
    from artplan_msgs.msg import EpisodeResult
    from geometry_msgs.msg import PoseStamped
    from rclpy.action import ActionClient

    ros, _pub, results = goal_graph
    client = ActionClient(ros.node, Navigate, 'navigate')
    assert client.wait_for_server(timeout_sec=60), 'no navigate action server'
    done = []
    ros.node.create_subscription(EpisodeResult, 'episode_result', done.append, 100)
    poses = []
    ros.node.create_subscription(PoseStamped, 'pose', poses.append, 100)

    # 1. a goal in the unknown block (-1 = obstacle) is refused with the reason; sent again
    # while no answer comes (call_until_answered's reason), as is its result: a repeat of
    # this goal is refused as the first, and once answered the later goals' answers come
    h = _answered(ros, lambda: client.send_goal_async(_goal(_pose(*_xy(25, 85)))))
    res = _answered(ros, h.get_result_async)
    assert res.status == GoalStatus.STATUS_ABORTED and 'lies in an obstacle' in res.result.reason

    # 2. a goal across the wall, on the external map: feedback, then the result
    fb = []
    gx, gy = _xy(5, 110)
    h = _send(ros, client, _pose(gx, gy), lambda m: fb.append(m.feedback))
    assert h.accepted
    res = _result(ros, h)
    assert res.status == GoalStatus.STATUS_SUCCEEDED, res.result.reason
    r = res.result
    assert r.reached and r.reason == 'goal' and r.path_length > 0
    last = r.path.poses[-1].pose.position
    assert (last.x, last.y) == pytest.approx((gx, gy))
    assert r.path.header.frame_id == 'map' and fb
    steps = [f.step for f in fb]
    assert steps == sorted(set(steps)) and steps[-1] <= len(r.path.poses) - 1
    for f in fb:                      # each feedback pose is a pose of the executed path
        p = f.current_pose.pose.position
        q = r.path.poses[f.step].pose.position
        assert f.current_pose.header.frame_id == 'map' and (p.x, p.y) == pytest.approx((q.x, q.y))

    # 3. a second goal preempts the first: the first ends aborted with reason 'preempted'.
    # The second is sent at the first's first feedback; on a loaded machine the first can
    # reach its far goal before the second is in (it then must have succeeded), so it is
    # tried again, from where the robot stands, toward another far corner
    for far in (_xy(SIDE - 2, 2), _xy(2, SIDE - 2), _xy(SIDE - 2, 2)):
        second = []

        def on_fb(_m):
            if not second:
                second.append(client.send_goal_async(_goal(_pose(*_xy(70, 60)))))
        r1 = _result(ros, _send(ros, client, _pose(*far), on_fb))
        assert ros.spin_until(lambda: bool(second) and second[0].done(), 30), 'no 2nd goal'
        r2 = _result(ros, second[0].result())
        assert r2.status == GoalStatus.STATUS_SUCCEEDED and r2.result.reached
        if r1.status != GoalStatus.STATUS_SUCCEEDED:
            break
    assert r1.status == GoalStatus.STATUS_ABORTED and r1.result.reason == 'preempted', \
        (r1.status, r1.result.reason)

    # 4. cancel stops the robot
    fb = []
    h = _send(ros, client, _pose(*_xy(2, 2)), fb.append)
    assert ros.spin_until(lambda: fb, 30), 'no feedback'
    cancel = h.cancel_goal_async()
    assert ros.spin_until(cancel.done, 30)
    rc = _result(ros, h)
    assert rc.status == GoalStatus.STATUS_CANCELED and rc.result.reason == 'canceled'
    assert not rc.result.reached
    t_end = ros.node.get_clock().now().nanoseconds
    ros.spin_until(lambda: False, 1.0)
    late = [p for p in poses if p.header.stamp.sec * 10**9 + p.header.stamp.nanosec > t_end]
    assert not late, 'the robot moved after the cancel'

    # 5. a PoseStamped on goal_pose (RViz 2D Goal Pose) starts an episode
    before = len(done)
    gp = ros.node.create_publisher(PoseStamped, 'goal_pose', 10)
    assert ros.spin_until(lambda: gp.get_subscription_count() > 0, 30)
    gp.publish(_pose(*_xy(100, 100)))
    assert ros.spin_until(lambda: len(done) > before, 120), 'goal_pose started no episode'
    assert done[-1].reached_goal and done[-1].paradigm == 'goal'
    # experience is updated as in scenario runs: k and N of every episode in the results file
    lines = results.read_text().splitlines()
    assert len(lines) == len(done)


def test_goal_in_another_frame_is_rejected(goal_graph):
    from artplan_msgs.action import Navigate
    from rclpy.action import ActionClient

    ros, _pub, _results = goal_graph
    client = ActionClient(ros.node, Navigate, 'navigate')
    assert client.wait_for_server(timeout_sec=60)
    h = _send(ros, client, _pose(0.0, 0.0, frame='odom'), None)
    assert not h.accepted


def test_goal_on_a_scenario_files_map_from_the_robots_pose(procs, ros, tmp_path):
    """
    Check a goal on a scenario file's map starts from the robot's pose.

    serve_goals with a scenario file: the goal episode runs on scenario 0's map from its start
    (inline map, resolution 1 m), and the next goal starts where the robot stopped.
    """
    from artplan_msgs.action import Navigate
    from rclpy.action import ActionClient
    from ros_helpers import SMOKE

    procs.node('world', '-p', f'scenario_file:={SMOKE}')
    procs.node('vision')
    procs.node('recognizer')
    procs.node('planner', '-p', 'serve_goals:=true', '-p', 'seed:=1')
    client = ActionClient(ros.node, Navigate, 'navigate')
    assert client.wait_for_server(timeout_sec=60)
    # smoke_open: 7 x 7, start (6, 5); the cell (1, 1) has its centre at (1.5, 5.5) m
    h = _send(ros, client, _pose(1.5, 5.5), None)
    r = _result(ros, h).result
    assert r.reached and r.reason == 'goal'
    first = r.path.poses[0].pose.position
    assert (first.x, first.y) == pytest.approx((5.5, 0.5))       # scenario 0's start cell
    h = _send(ros, client, _pose(6.5, 6.5), None)
    r = _result(ros, h).result
    first = r.path.poses[0].pose.position
    assert r.reached and (first.x, first.y) == pytest.approx((1.5, 5.5))   # where it stopped
