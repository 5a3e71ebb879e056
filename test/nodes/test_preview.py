# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The next episode ahead (docs/architecture.md, the boundary between two episodes).

The planner classifies episode i + 1 on its preview right behind episode i's commit
and sends its first move on the answer, before the world and vision have started it
(nodes/planner.py `_classify_preview`). That is the in-process order only if the
preview event, map, structure view and step-0 flags are exactly the START's, map's,
view's and step-0 flags' of that episode, and if the world and vision answer a first
move that comes before its start. Real world and vision processes on the test's own
domain, this process in the ring's place; the planner's check of a START against its
preview on a real node.
"""

from __future__ import annotations

import numpy as np
import pytest
from ros_helpers import SMOKE

pytestmark = [pytest.mark.ros]


def _fields(msg, skip=('header',)) -> dict:
    """Return a message's fields by name, without `skip`."""
    return {name: getattr(msg, name) for name in msg.get_fields_and_field_types()
            if name not in skip}


class _Seen:
    """This process's subscriptions to the preview topics and the episode's own."""

    def __init__(self, ros) -> None:
        from artplan_msgs.msg import EpisodeEvent, MoveResult, SensorFlags
        from artplan_ros.nodes.common import PREVIEW_TOPICS, QOS_EVENTS, QOS_LATCHED, QOS_STEP
        from nav_msgs.msg import OccupancyGrid

        types = {'episode_preview': EpisodeEvent, 'map_preview': OccupancyGrid,
                 'structure_view_preview': OccupancyGrid, 'sensor_flags_preview': SensorFlags}
        assert {t.name for t in PREVIEW_TOPICS} == set(types)
        self.got: dict[str, list] = {name: [] for name in types}
        node = self.node = ros.node
        self.subs = [node.create_subscription(kind, name, self.got[name].append, QOS_STEP)
                     for name, kind in types.items()]
        for name, kind, qos in (('episode_event', EpisodeEvent, QOS_EVENTS),
                                ('structure_view', OccupancyGrid, QOS_LATCHED),
                                ('map', OccupancyGrid, QOS_LATCHED),
                                ('sensor_flags', SensorFlags, QOS_STEP),
                                ('move_result', MoveResult, QOS_STEP)):
            self.got[name] = []
            node.create_subscription(kind, name, self.got[name].append, qos)

    def by_stamp(self, topic: str, stamp):
        """Return the last message of `topic` with the episode stamp `stamp` (or None)."""
        def key(m):
            return m.info.map_load_time if hasattr(m, 'info') else m.header.stamp
        found = [m for m in self.got[topic] if key(m) == stamp]
        return found[-1] if found else None


def _start_until_seen(ros, seen: _Seen, cli, index: int, out, also=lambda: True):
    """
    Start episode `index` until this node saw its START, view, step-0 flags, map (and `also`).

    Every topic here but the latched ones is volatile: a writer that has not matched this
    node's reader yet (discovery runs both ways) loses a message; started again, it comes.
    """
    from artplan_msgs.srv import StartEpisode
    for _ in range(10):
        resp = ros.call(cli, StartEpisode.Request(index=index), timeout=60)
        assert resp.ok, (resp.error, out())
        key = resp.event.header.stamp
        if ros.spin_until(lambda: seen.by_stamp('structure_view', key) is not None
                          and seen.by_stamp('map', key) is not None
                          and any(f.episode == index and f.step == 0
                                  and f.header.stamp == key for f in seen.got['sensor_flags'])
                          and also(), 5):
            flags = [f for f in seen.got['sensor_flags'] if f.header.stamp == key][-1]
            return (resp.event, seen.by_stamp('structure_view', key), flags,
                    seen.by_stamp('map', key))
    raise AssertionError(f'episode {index} or its preview never seen: {out()}')


def _preview_of(ros, seen: _Seen, index: int, out):
    """Return episode `index`'s preview: event, map, view, step-0 flags (paired by stamp)."""
    assert ros.spin_until(lambda: any(e.episode == index for e in seen.got['episode_preview']),
                          30), out()
    ev = [e for e in seen.got['episode_preview'] if e.episode == index][-1]
    stamp = ev.header.stamp
    assert ros.spin_until(lambda: seen.by_stamp('map_preview', stamp) is not None
                          and seen.by_stamp('structure_view_preview', stamp) is not None
                          and seen.by_stamp('sensor_flags_preview', stamp) is not None,
                          30), out()
    return (ev, seen.by_stamp('map_preview', stamp), seen.by_stamp('structure_view_preview',
                                                                   stamp),
            seen.by_stamp('sensor_flags_preview', stamp))


def test_preview_is_the_next_start_view_and_step_0(procs, ros):
    from artplan_msgs.msg import EpisodeEvent
    from artplan_msgs.srv import StartEpisode
    from artplan_ros.convert import msg_to_reading, occupancy_to_grid, view_robot_cell
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.core.shortest import shortest_path_length
    from artplan_ros.core.vision import VIEW_DEFAULTS, VisionSensor

    world = procs.node('world', '-p', f'scenario_file:={SMOKE}')
    vision = procs.node('vision')
    seen = _Seen(ros)
    out = lambda: world.output() + vision.output()  # noqa: E731
    assert ros.spin_until(lambda: all(s.get_publisher_count() for s in seen.subs), 60), out()
    cli = ros.node.create_client(StartEpisode, 'start_episode')

    # once a start is answered (and the episode reaches its 2nd step, or 20 ms pass) the
    # world previews the next episode and vision senses it ahead
    _start_until_seen(ros, seen, cli, 0, out,
                      lambda: any(e.episode == 1 for e in seen.got['episode_preview']))
    pev, pmap, pview, pflags = _preview_of(ros, seen, 1, out)
    assert pev.event == EpisodeEvent.START and (pflags.episode, pflags.step) == (1, 0)

    ev, view, flags, grid = _start_until_seen(ros, seen, cli, 1, out)
    assert _fields(ev) == _fields(pev)                  # the START is the preview's event
    assert ev.header.stamp != pev.header.stamp          # stamped anew: its own episode stamp
    assert grid.data == pmap.data and _fields(grid.info, ('map_load_time',)) == _fields(
        pmap.info, ('map_load_time',))
    assert view.data == pview.data and view_robot_cell(view) == view_robot_cell(pview)
    assert _fields(flags) == _fields(pflags)            # step 0 sensed ahead: the same
    # and they are the scenario's: its cells, start, goal, shortest path, what sensing gives
    sc = load_scenarios(SMOKE)[1]
    assert (ev.scenario, (ev.start_row, ev.start_col), (ev.goal_row, ev.goal_col),
            (ev.rows, ev.cols), ev.shortest_path) == (
        sc.name, sc.start, sc.goal, sc.grid.shape, shortest_path_length(sc.grid, sc.start,
                                                                        sc.goal))
    assert np.array_equal(occupancy_to_grid(grid), sc.grid.astype(np.uint8))
    sensor = VisionSensor(**VIEW_DEFAULTS)
    assert np.array_equal(occupancy_to_grid(view), sensor.structure_view(sc.grid, sc.start))
    assert msg_to_reading(flags) == sensor.sense(sc.grid.tolist(), sc.start)


def test_a_first_move_before_its_start_is_answered_once_it_starts(procs, ros):
    """The planner's first move on a preview can reach the world before the start does."""
    from artplan_msgs.msg import Move as MoveMsg
    from artplan_msgs.srv import StartEpisode
    from artplan_ros.convert import msg_to_reading
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.core.types import Direction, Move
    from artplan_ros.core.vision import VIEW_DEFAULTS, VisionSensor
    from artplan_ros.core.workspace import WorkSpace
    from artplan_ros.nodes.common import QOS_STEP

    world = procs.node('world', '-p', f'scenario_file:={SMOKE}')
    vision = procs.node('vision')
    seen = _Seen(ros)
    out = lambda: world.output() + vision.output()  # noqa: E731
    pub = ros.node.create_publisher(MoveMsg, 'move', QOS_STEP)
    assert ros.spin_until(lambda: all(s.get_publisher_count() for s in seen.subs)
                          and pub.get_subscription_count() > 0, 60), out()
    ros.spin_until(lambda: False, 1.0)      # the world's reader matches this writer too
    cli = ros.node.create_client(StartEpisode, 'start_episode')
    _start_until_seen(ros, seen, cli, 0, out,
                      lambda: any(e.episode == 1 for e in seen.got['episode_preview']))
    _preview_of(ros, seen, 1, out)          # the world has episode 1 prepared

    for _ in range(3):                      # before its start: held (the last one), not lost
        pub.publish(MoveMsg(episode=1, step=1, direction=int(Direction.FORWARD), distance=1))
        ros.spin_until(lambda: False, 0.1)
    assert not [m for m in seen.got['move_result'] if m.episode == 1], out()
    ev, _, _, _ = _start_until_seen(ros, seen, cli, 1, out)
    assert ros.spin_until(lambda: any(f.episode == 1 and f.step == 1
                                      for f in seen.got['sensor_flags']), 10), out()
    ros.spin_until(lambda: False, 0.3)
    results = [m for m in seen.got['move_result'] if m.episode == 1]
    assert [(m.step, m.header.stamp != ev.header.stamp) for m in results] == [(1, True)]
    sc = load_scenarios(SMOKE)[1]
    outcome = WorkSpace(sc).apply(Move(Direction.FORWARD, 1))
    assert (results[0].row, results[0].col, results[0].moved, results[0].collision) == (
        *outcome.position, outcome.moved, outcome.collision)
    flags = [f for f in seen.got['sensor_flags'] if f.episode == 1 and f.step == 1]
    assert len(flags) == 1
    sensor = VisionSensor(**VIEW_DEFAULTS)
    assert msg_to_reading(flags[0]) == sensor.sense(sc.grid.tolist(), outcome.position)
    assert 'dropped move' not in world.output()


def test_vision_answers_a_step_1_result_that_comes_before_its_start(procs, ros):
    """This process as the world: the move result of a previewed episode before its START."""
    from artplan_msgs.msg import EpisodeEvent, MoveResult
    from artplan_ros.convert import grid_to_occupancy, msg_to_reading
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.core.vision import VIEW_DEFAULTS, VisionSensor
    from artplan_ros.nodes.common import QOS_EVENTS, QOS_LATCHED, QOS_STEP
    from nav_msgs.msg import OccupancyGrid
    from rclpy.time import Time

    vision = procs.node('vision')
    seen = _Seen(ros)
    node = ros.node
    pubs = {name: node.create_publisher(kind, name, qos) for name, kind, qos in (
        ('map_preview', OccupancyGrid, QOS_STEP), ('episode_preview', EpisodeEvent, QOS_STEP),
        ('map', OccupancyGrid, QOS_LATCHED), ('episode_event', EpisodeEvent, QOS_EVENTS),
        ('move_result', MoveResult, QOS_STEP))}
    assert ros.spin_until(lambda: all(p.get_subscription_count() for p in pubs.values())
                          and seen.subs[2].get_publisher_count(), 60), vision.output()
    ros.spin_until(lambda: False, 1.0)      # vision's readers match these writers too
    sc = load_scenarios(SMOKE)[1]
    rows, cols = sc.grid.shape

    def event(stamp_ns: int) -> EpisodeEvent:
        ev = EpisodeEvent(event=EpisodeEvent.START, episode=1, scenario=sc.name,
                          paradigm=sc.paradigm, start_row=sc.start[0], start_col=sc.start[1],
                          goal_row=sc.goal[0], goal_col=sc.goal[1], rows=rows, cols=cols,
                          shortest_path=5, resolution=1.0)
        ev.header.stamp = Time(nanoseconds=stamp_ns).to_msg()
        return ev

    def grid(stamp_ns: int) -> OccupancyGrid:
        return grid_to_occupancy(sc.grid, stamp=Time(nanoseconds=stamp_ns).to_msg())

    for attempt in range(10):              # volatile: sent again until vision sensed it
        pubs['map_preview'].publish(grid(1000 + attempt))
        pubs['episode_preview'].publish(event(1000 + attempt))
        if ros.spin_until(lambda: seen.got['structure_view_preview'], 2):
            break
    assert seen.got['structure_view_preview'], vision.output()
    cell = (sc.start[0] - 1, sc.start[1])
    pubs['move_result'].publish(MoveResult(episode=1, step=1, direction=1, requested=1, moved=1,
                                           row=cell[0], col=cell[1]))
    ros.spin_until(lambda: False, 0.3)
    assert not seen.got['sensor_flags'], vision.output()        # held: no episode yet
    pubs['map'].publish(grid(5000))
    pubs['episode_event'].publish(event(5000))
    assert ros.spin_until(lambda: any(f.step == 1 for f in seen.got['sensor_flags']), 10), \
        vision.output()
    got = [(f.episode, f.step) for f in seen.got['sensor_flags']]
    assert got == [(1, 0), (1, 1)], got
    sensor = VisionSensor(**VIEW_DEFAULTS)
    assert msg_to_reading(seen.got['sensor_flags'][1]) == sensor.sense(sc.grid.tolist(), cell)
    assert 'dropped move_result' not in vision.output()


def test_the_planner_stops_on_a_start_that_is_not_its_preview(ros):
    """_check_preview on a real planner node: the START, view and step 0 against the preview."""
    import threading

    from artplan_msgs.msg import EpisodeEvent
    from artplan_msgs.srv import StartEpisode
    from artplan_ros.convert import view_to_msg
    from artplan_ros.nodes.planner import GiveUp, PlannerNode
    from artplan_ros.nodes.wire import grid_stamp, SENSOR_FLAGS, Writer
    from rclpy.serialization import serialize_message
    from rclpy.task import Future
    from rclpy.time import Time

    node = PlannerNode(threading.Event(), context=ros.context)
    try:
        view = np.zeros((5, 5), dtype=np.uint8)
        view[1, 1:4] = 1
        pack = Writer(SENSOR_FLAGS).pack
        fixed = [2, 0, 4, 3] + [False] * 8 + [1, 2, 3, 4, 1, 3, 0, 0, 0, False, False]

        def case(change: str):
            """Return _check_preview's refusal (None: accepted) for the START changed so."""
            pre_stamp, stamp = Time(nanoseconds=10).to_msg(), Time(nanoseconds=20).to_msg()
            pre = EpisodeEvent(event=EpisodeEvent.START, episode=2, scenario='s',
                               start_row=4, start_col=3, goal_row=0, goal_col=3, rows=5,
                               cols=5, shortest_path=4)
            ev = EpisodeEvent(**_fields(pre))
            ev.header.stamp = stamp
            real_view, real_fixed = view.copy(), list(fixed)
            if change == 'goal':
                ev.goal_col = 2
            elif change == 'view':
                real_view[3, 3] = 1
            elif change == 'flags':
                real_fixed[4] = True            # an obstacle in front
            resp = StartEpisode.Response(ok=True, count=4, event=ev)
            fut = Future()
            fut.set_result(resp)
            pview = serialize_message(view_to_msg(view, (4, 2), stamp=pre_stamp))
            node._previewed = (2, pre, grid_stamp(pview)[1], pack(0, 10, *fixed), fut)
            node.views[(0, 20)] = serialize_message(view_to_msg(real_view, (4, 2),
                                                                stamp=stamp))
            node.starts0[(0, 20)] = node._read_flags(pack(0, 20, *real_fixed))
            try:
                node._check_preview(ros.executor, 2)
            except GiveUp as exc:
                return str(exc)
            return None

        assert case('none') is None
        assert 'goal_col' in case('goal')
        assert 'structure view' in case('view')
        assert 'step-0 sensor_flags' in case('flags')
        node._previewed = None
        node._check_preview(ros.executor, 2)     # an episode not run on a preview: nothing
    finally:
        node.destroy_node()
