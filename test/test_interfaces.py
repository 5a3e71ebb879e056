# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""artplan_msgs over real Fast DDS between processes, and CDR parity with rosbags."""

from __future__ import annotations

import subprocess
import sys
import textwrap

from conftest import REPO
import pytest

MSG_DIR = REPO / 'msg_defs' / 'msg'

LISTENER = textwrap.dedent(
    """
    import sys, rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from artplan_msgs.msg import ActionPlan
    rclpy.init()
    node = rclpy.create_node("listener")
    got = []
    node.create_subscription(ActionPlan, "plan", got.append,
                             QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    print("READY", flush=True)
    while rclpy.ok() and not got:
        rclpy.spin_once(node, timeout_sec=0.1)
    m = got[0]
    print("GOT", m.class_id, m.scenario, [(x.direction, x.distance) for x in m.moves],
          m.total_reward, flush=True)
    rclpy.shutdown()
    """
)


@pytest.mark.ros
def test_action_plan_crosses_processes_over_fastdds(ros_env):
    from artplan_msgs.msg import ActionPlan, Move
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    listener = subprocess.Popen([sys.executable, '-c', LISTENER], env=ros_env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert listener.stdout.readline().strip() == 'READY'
        ctx = rclpy.Context()
        rclpy.init(context=ctx)
        try:
            node = rclpy.create_node('talker', context=ctx)
            assert node.get_fully_qualified_name() == '/talker'
            import rclpy.utilities
            assert rclpy.utilities.get_rmw_implementation_identifier() == 'rmw_fastrtps_cpp'
            pub = node.create_publisher(
                ActionPlan, 'plan', QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
            )
            msg = ActionPlan(class_id=7, scenario='wall-3', total_reward=2.5,
                             moves=[Move(direction=Move.LEFT, distance=3),
                                    Move(direction=Move.FORWARD, distance=9)])
            out = None
            for _ in range(100):  # publish until the listener has matched and answered
                pub.publish(msg)
                try:
                    out, err = listener.communicate(timeout=0.1)
                    break
                except subprocess.TimeoutExpired:
                    continue
            assert out is not None, 'listener never received the message'
            assert 'GOT 7 wall-3 [(2, 3), (0, 9)] 2.5' in out, err
        finally:
            rclpy.shutdown(context=ctx)
    finally:
        if listener.poll() is None:
            listener.kill()
        listener.wait()


def _typestore():
    from rosbags.typesys import get_types_from_msg, get_typestore, Stores

    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for path in sorted(MSG_DIR.glob('*.msg')):
        types.update(get_types_from_msg(path.read_text(), f'artplan_msgs/msg/{path.stem}'))
    store.register(types)
    return store


def test_cdr_bytes_match_rosbags_typestore():
    from artplan_msgs.msg import ActionPlan, Move, SensorFlags
    from rclpy.serialization import deserialize_message, serialize_message

    store = _typestore()
    plan = ActionPlan(class_id=-3, scenario='cul-de-sac', total_reward=-0.75, path_length=17,
                      moves=[Move(direction=Move.BACKWARD, distance=2, step=4)])
    plan.header.frame_id = 'map'
    plan.header.stamp.sec = 12
    raw = serialize_message(plan)
    decoded = store.deserialize_cdr(raw, 'artplan_msgs/msg/ActionPlan')
    assert decoded.class_id == -3 and decoded.scenario == 'cul-de-sac'
    assert decoded.header.stamp.sec == 12 and decoded.header.frame_id == 'map'
    assert [(m.direction, m.distance, m.step) for m in decoded.moves] == [(1, 2, 4)]
    assert decoded.total_reward == -0.75 and decoded.path_length == 17
    # Fast CDR leaves alignment padding uninitialised, so compare lengths and
    # decoded values rather than raw bytes.
    again_raw = bytes(store.serialize_cdr(decoded, 'artplan_msgs/msg/ActionPlan'))
    assert len(again_raw) == len(raw)
    assert deserialize_message(again_raw, ActionPlan) == plan

    flags = SensorFlags(front=True, right=True, free_front=0, free_left=3, far_range=3, step=9)
    back = store.serialize_cdr(store.deserialize_cdr(serialize_message(flags),
                                                     'artplan_msgs/msg/SensorFlags'),
                               'artplan_msgs/msg/SensorFlags')
    again = deserialize_message(bytes(back), SensorFlags)
    assert again == flags


@pytest.mark.parametrize(
    'shape, robot', [((20, 7), (17, 3)), ((20, 20), (17, 10)), ((5, 9), (0, 8))]
)
def test_structure_view_message_says_where_the_robot_is(shape, robot):
    """
    Check that the structure view message says where the robot is.

    The vision node's view is in the robot's frame (origin puts the robot at 0, 0), so the
    planner reads the robot's cell back from the message alone.
    """
    from artplan_ros.convert import occupancy_to_grid, view_robot_cell, view_to_msg
    import numpy as np

    view = (np.random.default_rng(1).random(shape) < 0.3).astype(np.uint8)
    msg = view_to_msg(view, robot, frame_id='base_link', resolution=0.5)
    assert view_robot_cell(msg) == robot
    assert (occupancy_to_grid(msg) == view).all()
    x = msg.info.origin.position.x + robot[1] * 0.5          # the robot cell's position
    y = msg.info.origin.position.y + (shape[0] - 1 - robot[0]) * 0.5
    assert (x, y) == (0.0, 0.0)
