# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The live node over a real socket, with a Foxglove-protocol client.

The live node over a real socket: a Foxglove-protocol WebSocket client (the `websockets`
package) connects, subscribes to map and pose, and decodes the CDR payloads with rclpy.
"""

from __future__ import annotations

import asyncio
import json
import socket
import struct

import numpy as np
import pytest

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def _map():
    from nav_msgs.msg import OccupancyGrid
    m = OccupancyGrid()
    m.header.frame_id = 'map'
    m.info.resolution = 0.25
    m.info.width, m.info.height = 6, 5
    m.info.origin.position.x, m.info.origin.position.y = -1.0, 2.0
    m.info.origin.orientation.w = 1.0
    m.data = [0, 100, -1, 0, 0, 100] * 5
    return m


def _pose(x):
    from geometry_msgs.msg import PoseStamped
    p = PoseStamped()
    p.header.frame_id = 'map'
    p.pose.position.x, p.pose.position.y = x, 1.5
    p.pose.orientation.w = 1.0
    return p


async def _client(port: int, want: dict[str, int], timeout: float, got=None, subscribed=None):
    """
    Foxglove WebSocket protocol: serverInfo, advertise, subscribe, binary MessageData.

    `got` ({topic: [payload, ...]}, filled as frames come) lets a caller watch progress;
    `subscribed` (a threading.Event) is set once every wanted topic's subscribe is sent.
    """
    import websockets

    topics = set(want)
    got = {t: [] for t in topics} if got is None else got
    async with websockets.connect(f'ws://127.0.0.1:{port}', subprotocols=['foxglove.sdk.v1'],
                                  open_timeout=timeout) as ws:
        channels, subs, next_id = {}, {}, 1

        async def loop():
            nonlocal next_id
            async for frame in ws:
                if isinstance(frame, str):
                    msg = json.loads(frame)
                    if msg.get('op') == 'advertise':
                        new = []
                        for ch in msg['channels']:
                            channels[ch['id']] = ch
                            if ch['topic'].lstrip('/') in topics:
                                subs[next_id] = ch
                                new.append({'id': next_id, 'channelId': ch['id']})
                                next_id += 1
                        if new:
                            await ws.send(json.dumps({'op': 'subscribe', 'subscriptions': new}))
                        if subscribed is not None and topics <= {
                                ch['topic'].lstrip('/') for ch in subs.values()}:
                            subscribed.set()
                    continue
                if frame[0] != 0x01:                       # MessageData
                    continue
                sub_id, _log_time = struct.unpack_from('<IQ', frame, 1)
                got[subs[sub_id]['topic'].lstrip('/')].append(bytes(frame[13:]))
                if all(len(got[t]) >= n for t, n in want.items()):
                    return
        await asyncio.wait_for(loop(), timeout)
        return got, subs


def test_foxglove_client_receives_map_and_pose_as_cdr(procs, ros):
    from artplan_ros.nodes.common import QOS_LATCHED, QOS_STEP
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import OccupancyGrid
    from rclpy.serialization import deserialize_message

    port = _free_port()
    live = procs.node('live', '-p', f'live_port:={port}')
    map_pub = ros.node.create_publisher(OccupancyGrid, 'map', QOS_LATCHED)
    pose_pub = ros.node.create_publisher(PoseStamped, 'pose', QOS_STEP)
    map_pub.publish(_map())                      # before any client: latched, re-sent on subscribe
    assert ros.spin_until(lambda: pose_pub.get_subscription_count() > 0, 60), live.output()
    xs = iter(range(1000))
    ros.node.create_timer(0.05, lambda: pose_pub.publish(_pose(float(next(xs)))))

    import threading
    out = {}
    t = threading.Thread(target=lambda: out.update(
        r=asyncio.run(_client(port, {'map': 1, 'pose': 3}, 60))))
    t.start()
    while t.is_alive():
        ros.executor.spin_once(timeout_sec=0.05)
    got, subs = out['r']
    by_topic = {ch['topic'].lstrip('/'): ch for ch in subs.values()}
    assert by_topic['map']['schemaName'] == 'nav_msgs/msg/OccupancyGrid'
    assert by_topic['map']['encoding'] == 'cdr' and by_topic['map']['schemaEncoding'] == 'ros2msg'
    assert 'MSG: geometry_msgs/Pose' in by_topic['map']['schema']
    m = deserialize_message(got['map'][0], OccupancyGrid)
    want = _map()
    assert (m.info.width, m.info.height, m.info.resolution) == (6, 5, 0.25)
    assert (m.info.origin.position.x, m.info.origin.position.y) == (-1.0, 2.0)
    assert list(m.data) == list(want.data) and m.header.frame_id == 'map'
    poses = [deserialize_message(b, PoseStamped) for b in got['pose']]
    xs_seen = [p.pose.position.x for p in poses]
    assert xs_seen == sorted(xs_seen) and all(p.pose.position.y == 1.5 for p in poses)
    assert all(p.header.frame_id == 'map' for p in poses)


def test_the_live_view_composed_into_the_world_serves_its_map_and_pose(procs, ros):
    """
    `world --compose live` (what bringup --live starts): one process serves Foxglove.

    The live node shares the world's process and executor; the world hands it the pose
    in the process (serialized there, no DDS publication: nobody else subscribes). A
    Foxglove-protocol client gets the map and the poses of an episode started and moved
    through the world's own interfaces, as CDR that decodes to the scenario's cells.
    """
    import threading

    from artplan_msgs.msg import Move
    from artplan_msgs.srv import StartEpisode
    from artplan_ros.convert import cell_to_pose, occupancy_to_grid
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.nodes.common import msg_class, QOS_LATCHED, QOS_STEP, TOPIC_BY_NAME
    from artplan_ros.nodes.live import LIVE_TOPICS
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import OccupancyGrid
    from rclpy.serialization import deserialize_message
    from ros_helpers import SMOKE
    from std_msgs.msg import Empty

    port = _free_port()
    world = procs.node('world', '-p', f'scenario_file:={SMOKE}', '-p', f'live_port:={port}',
                       args=('--compose', 'live'))
    # the topics other nodes publish: with a publisher each the live view gets ready
    others = [ros.node.create_publisher(msg_class(TOPIC_BY_NAME[t].type), t, TOPIC_BY_NAME[t].qos)
              for t in LIVE_TOPICS if TOPIC_BY_NAME[t].publisher != 'world']
    ready = []
    ros.node.create_subscription(Empty, 'live_ready', ready.append, QOS_LATCHED)
    assert ros.spin_until(lambda: bool(ready), 60), world.output()
    assert {'world', 'live'} <= ros.node_names(), ros.node_names()
    out, subscribed = {}, threading.Event()
    t = threading.Thread(target=lambda: out.update(
        r=asyncio.run(_client(port, {'map': 1, 'pose': 2}, 60, subscribed=subscribed))))
    t.start()
    assert ros.spin_until(subscribed.is_set, 60), world.output()   # before the start pose
    cli = ros.node.create_client(StartEpisode, 'start_episode')
    resp = ros.call(cli, StartEpisode.Request(index=1), timeout=60)
    assert resp.ok, world.output()
    move_pub = ros.node.create_publisher(Move, 'move', QOS_STEP)
    assert ros.spin_until(lambda: move_pub.get_subscription_count() > 0, 30), world.output()
    move_pub.publish(Move(episode=1, step=1, direction=Move.FORWARD, distance=1))
    while t.is_alive():
        ros.executor.spin_once(timeout_sec=0.05)
    assert 'r' in out, world.output()
    got, _subs = out['r']
    sc = load_scenarios(SMOKE)[1]
    m = deserialize_message(got['map'][0], OccupancyGrid)
    assert np.array_equal(occupancy_to_grid(m), sc.grid.astype(np.uint8))
    rows = sc.grid.shape[0]
    start, after = sc.start, (sc.start[0] - 1, sc.start[1])         # one cell forward
    for raw, cell in zip(got['pose'], (start, after)):
        p = deserialize_message(raw, PoseStamped)
        want = cell_to_pose(cell, rows, resolution=m.info.resolution)
        assert p.header.frame_id == 'map', p
        assert (p.pose.position.x, p.pose.position.y) == pytest.approx(
            (want.pose.position.x, want.pose.position.y)), (p, cell)
    assert 'forwarded' not in world.output()            # still serving (its stop logs it)
    del others


def test_a_live_node_that_falls_behind_still_forwards_every_message(procs, ros):
    """
    The live node (ready, forwarding in batches) is stopped while 300 poses are published.

    Niced on a busy machine its callbacks lag the lock-step ring; its subscriptions'
    history (LIVE_DEPTH) holds what it has not forwarded yet, where the topic's own
    depth (10) would drop all but the last ones. The publisher here keeps its 300 (depth
    1000) so only the live node's side is tested.
    """
    import copy
    import os
    import signal
    import threading

    from artplan_ros.nodes.common import QOS_LATCHED, QOS_STEP, TOPIC_BY_NAME
    from artplan_ros.nodes.live import LIVE_TOPICS
    from artplan_ros.nodes.common import msg_class
    from geometry_msgs.msg import PoseStamped
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import Empty

    port = _free_port()
    live = procs.node('live', '-p', f'live_port:={port}', '-p', 'live_nice:=0')
    qos = copy.copy(QOS_STEP)
    qos.depth = 1000
    pose_pub = ros.node.create_publisher(PoseStamped, 'pose', qos)
    # a publisher on every other served topic: the node gets ready and forwards in batches
    others = [ros.node.create_publisher(msg_class(TOPIC_BY_NAME[t].type), t, TOPIC_BY_NAME[t].qos)
              for t in LIVE_TOPICS if t not in ('map', 'pose')]
    ready = []
    ros.node.create_subscription(Empty, 'live_ready', ready.append, QOS_LATCHED)
    assert ros.spin_until(lambda: ready and pose_pub.get_subscription_count() > 0, 60), (
        live.output())
    got = {'pose': []}
    total = 300
    t = threading.Thread(target=lambda: asyncio.run(_client(port, {'pose': 10 ** 9}, 120, got)),
                         daemon=True)
    t.start()
    warm = 0
    while not got['pose'] and warm < 600:      # until the client gets one: the path is open
        pose_pub.publish(_pose(-1.0 - warm))
        warm += 1
        ros.spin_until(lambda: bool(got['pose']), 0.1)
    assert got['pose'], live.output()

    def after_pause() -> list[float]:
        xs = (deserialize_message(b, PoseStamped).pose.position.x for b in list(got['pose']))
        return [x for x in xs if x >= 0]
    os.kill(live.pid, signal.SIGSTOP)
    try:
        for i in range(total):
            pose_pub.publish(_pose(float(i)))
    finally:
        os.kill(live.pid, signal.SIGCONT)
    ros.spin_until(lambda: len(after_pause()) >= total, 60)
    xs = after_pause()
    assert xs == [float(i) for i in range(total)], (
        f'{len(xs)} of {total} forwarded after the pause\n{live.output()}')
    del others              # kept to here: the node stayed ready


def _thread_nices(pid: int) -> dict[int, int]:
    """Return {thread id: nice value} of process `pid`, from /proc (field 19 of each stat)."""
    import os

    out = {}
    for tid in os.listdir(f'/proc/{pid}/task'):
        try:
            stat = open(f'/proc/{pid}/task/{tid}/stat').read()
        except OSError:                 # the thread has ended
            continue
        out[int(tid)] = int(stat.rsplit(')', 1)[1].split()[16])
    return out


def test_once_ready_every_thread_of_the_live_node_is_niced(procs, ros):
    """
    live_nice lowers the priority of every thread, not only the main one.

    On Linux the nice value is per thread: the DDS threads, which take each message
    off the transport, and the WebSocket server's were started before the node was
    ready, and os.nice in the main thread would leave them competing with the ring.
    """
    import os

    from artplan_ros.nodes.common import msg_class, QOS_LATCHED, TOPIC_BY_NAME
    from artplan_ros.nodes.live import LIVE_TOPICS
    from std_msgs.msg import Empty

    base = os.getpriority(os.PRIO_PROCESS, 0)        # the child starts at this thread's nice
    want = min(19, base + 7)
    live = procs.node('live', '-p', f'live_port:={_free_port()}', '-p', 'live_nice:=7')
    pubs = [ros.node.create_publisher(msg_class(TOPIC_BY_NAME[t].type), t, TOPIC_BY_NAME[t].qos)
            for t in LIVE_TOPICS if t != 'map']
    ready = []
    ros.node.create_subscription(Empty, 'live_ready', ready.append, QOS_LATCHED)
    assert ros.spin_until(lambda: bool(ready), 60), live.output()
    ros.spin_until(lambda: min(_thread_nices(live.pid).values()) >= want, 10)
    nices = _thread_nices(live.pid)
    assert len(nices) > 5, nices            # DDS and tokio threads are there to be checked
    assert all(n == want for n in nices.values()), (nices, live.output())
    del pubs


@pytest.mark.parametrize('live_process', [False, True], ids=['composed', 'own-process'])
def test_a_graph_run_with_live_is_forwarded_whole(tmp_path, live_process):
    """
    Check that a graph run with live is forwarded whole.

    run_graph(live_port=...) (artplan run --live): the planner waits for live_ready, so the
    live node forwards every step of even a short run. By default it runs inside the
    world's process (composed: no live.log, its lines in world.log; the pose handed over
    in the process, the step topics read best-effort); with live_process as its own process.
    """
    import re

    from artplan_ros.graph import run_graph
    from ros_helpers import lease_domain, ros_environment, SMOKE

    domain, handle = lease_domain()
    try:
        res = run_graph(SMOKE, seed=3, out_dir=tmp_path, env=ros_environment(domain), timeout=150,
                        live_port=_free_port(), live_process=live_process)
    finally:
        handle.close()
    logs = tmp_path / 'logs'
    assert (logs / 'live.log').exists() == live_process, sorted(p.name for p in logs.iterdir())
    log = (logs / ('live.log' if live_process else 'world.log')).read_text()
    counts = {k: int(v) for k, v in re.findall(r'/(\w+) (\d+)', log.split('forwarded', 1)[1])}
    # step-0 flags and start pose per episode
    steps = sum(r.moves for r in res) + len(res)
    assert counts['sensor_flags'] == counts['pose'] == steps, log
    assert counts['episode_result'] == counts['path'] == counts['map'] == len(res) == 4


def test_generated_schemas_are_current_and_a_changed_message_is_not_served_stale(monkeypatch):
    """live_schemas.py equals what rosbags generates now; with other .msg files it is not used."""
    from pathlib import Path

    from artplan_ros.nodes import live, live_schemas

    module = Path(live_schemas.__file__).read_text(encoding='utf-8')
    assert module == live.render_schemas(), (
        'artplan_ros/nodes/live_schemas.py is out of date; regenerate it as its docstring says')
    types = sorted(live_schemas.SCHEMAS)
    assert live.channel_schemas(types) == live_schemas.SCHEMAS
    monkeypatch.setattr(live_schemas, 'SCHEMAS', {t: 'stale' for t in types})
    assert live.channel_schemas(types) == {t: 'stale' for t in types}      # the fingerprint fits
    monkeypatch.setattr(live_schemas, 'ARTPLAN_MSGS', '0' * 64)           # messages changed since
    fresh = live.channel_schemas(types)
    assert fresh == live.schema_texts(types) and 'MSG: std_msgs/Header' in fresh[types[0]]


def test_a_graph_run_whose_live_port_is_taken_fails_with_one_clear_reason(tmp_path):
    """The composed live view cannot listen: the run fails naming the port, not a hang."""
    from artplan_ros.graph import GraphError, run_graph
    from ros_helpers import lease_domain, ros_environment, SMOKE

    with socket.socket() as taken:
        taken.bind(('127.0.0.1', 0))
        taken.listen()
        port = taken.getsockname()[1]
        domain, handle = lease_domain()
        try:
            with pytest.raises(GraphError) as err:
                run_graph(SMOKE, seed=3, out_dir=tmp_path, env=ros_environment(domain),
                          timeout=150, live_port=port)
        finally:
            handle.close()
    assert f'cannot start the Foxglove server on 127.0.0.1:{port}' in str(err.value), err.value
    assert 'world' in str(err.value), err.value
