# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
world: the work-space simulator around core.WorkSpace.

Loads the scenario file, starts an episode per `start_episode` request
(publishing the latched map and goal, the start pose and an EpisodeEvent),
applies each `move` (a move stops at contact; a collision is reported) and
answers with `move_result` + `pose`. Moves carry (episode, step) counters: a
repeated step re-sends the cached result (the planner's retry), any other
stale or out-of-order move is dropped with a log line.

The map's `info.map_load_time` and the EpisodeEvent's header stamp are the same
"episode stamp", so the vision node can pair an episode with its map without
relying on the order of two topics. While an episode runs (at the last one's
episode_result, else its 2nd move), the next scenario's START and map go out
ahead on `episode_preview` / `map_preview`
(paired by a stamp of their own; its START is the same message stamped anew),
and a first move of that episode that comes before its start is held and
answered once it has started (docs/architecture.md).

Map-file scenarios (core.mapfile) are published with the file's resolution and
origin; the ring's cells are the robot frame's (core.mapframe) and the event
says the heading. With `map_source:=topic` the work space is the
`nav_msgs/OccupancyGrid` another node publishes on `map` (unknown = obstacle)
and the world publishes no map; its episodes are goal episodes
(`start_episode` with `to_goal`: from the robot's current cell to a goal in
metres, what the planner's navigate action and goal_pose ask for), which also
run on a scenario file's current map.
"""

from __future__ import annotations

from artplan_ros.nodes._signals import install_early

if __name__ == '__main__':
    install_early()     # before the slow imports: a signal now still gives exit 0

import gc  # noqa: I100 (after install_early on purpose)
import sys
import threading
import time

from artplan_msgs.msg import EpisodeEvent, EpisodeResult
from artplan_msgs.msg import Move as MoveMsg
from artplan_msgs.msg import MoveResult
from artplan_msgs.srv import StartEpisode
from artplan_ros.convert import (cell_to_pose, frame_pose, grid_to_occupancy, MAX_GRID_SIDE,
                                 msg_to_move, occupancy_frame, occupancy_to_grid)
from artplan_ros.core.mapfile import MapData
from artplan_ros.core.mapframe import MapFrame, to_map_grid
from artplan_ros.core.scenarios import (load_scenario_parts, part_start, scenario_on_map,
                                        ScenarioError)
from artplan_ros.core.shortest import (keep_lengths, kept_lengths, shortest_path_length,
                                       warm_up)
from artplan_ros.core.workspace import WorkSpace
from artplan_ros.nodes.common import (ArtNode, BadInput, compose_guests, guarded, init_ros, Param,
                                      QOS_EVENTS, QOS_LATCHED, QOS_REPORT, QOS_STEP,
                                      startup_failed, StartupError, stop_on_signals)
from artplan_ros.nodes.isolation import RUN_ID_PARAM, RunGuard, ThrottledLog
from artplan_ros.nodes.wire import MOVE, MOVE_RESULT, Reader, Writer
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.time import Time

#: seconds between two asks whether anyone subscribes to the pose stream (see _pose_wanted)
POSE_RECHECK = 0.2
#: the step of an episode after whose move result the next scenario is prepared and previewed
#: (_prepare_next) if the last episode's episode_result did not come before
PREPARE_AT_STEP = 2
#: seconds after a start_episode answer when the next scenario is prepared if the episode did
#: not reach PREPARE_AT_STEP by then
PREPARE_DELAY = 0.02


class WorldNode(ArtNode):
    """Holds the scenarios and the current WorkSpace; serves start_episode, applies moves."""

    #: the pose stream goes to in-process taps too (a composed live view: no DDS hop)
    TAPPED = ('pose',)

    PARAMS = [
        Param(
            'scenario_file',
            '',
            "scenario YAML file (the planning core's format); required "
            'unless '
            'map_source is topic; several files separated by : follow one another',
        ),
        Param(
            'map_source',
            'file',
            "file: the scenario file's maps, published on map; topic: the "
            'OccupancyGrid another node publishes on map (unknown -1 = obstacle), goal episodes '
            'only',
        ),
        Param(
            'start_x',
            0.0,
            "map_source topic: the robot's first position x (metres, frame map)",
            -1e6,
            1e6,
        ),
        Param(
            'start_y',
            0.0,
            "map_source topic: the robot's first position y (metres, frame map)",
            -1e6,
            1e6,
        ),
        Param('frame_id', 'map', 'frame of the map, pose and goal messages'),
        Param(
            'resolution', 1.0, 'cell size in metres in the published map and poses', 0.001, 1000.0
        ),
        Param(
            'max_move_distance',
            256,
            'largest move distance (cells) accepted from a Move',
            1,
            65535,
        ),
        Param(
            'max_map_side',
            MAX_GRID_SIDE,
            'map_source topic: largest map side accepted from the map topic',
            1,
            4096,
        ),
        RUN_ID_PARAM,
    ]

    def __init__(self, stop, **kw) -> None:
        super().__init__('world', stop, **kw)
        path = self.p['scenario_file']
        self.source = self.p['map_source']
        if self.source not in ('file', 'topic'):
            raise StartupError(
                f"parameter 'map_source' must be file or topic, got {self.source!r}")
        self.scenarios = []
        self.parts: list = []          # the scenarios of each file of `scenario_file`
        if self.source == 'file' and not path:
            raise StartupError("parameter 'scenario_file' is empty: give the scenario YAML file")
        try:
            if path:
                self.parts = load_scenario_parts(path)
                self.scenarios = [sc for part in self.parts for sc in part]
        except ScenarioError as exc:
            raise StartupError(f'cannot load scenario file: {exc}') from None
        # each scenario's shortest path length kept by an earlier run (None: searched when
        # needed), and the indices searched here and not kept yet (keep_new_lengths)
        self.lengths: list[int | None] = kept_lengths(self.scenarios)
        self._searched: list[int] = []
        self.sc = None                 # the running (or last) episode's Scenario
        self.ext_map = None            # map_source topic: (MapData, map_load_time) of the last map
        self.robot_map_cell = None     # the robot's map cell after the last episode
        self.frame = self.p['frame_id']
        self.res = self.p['resolution']
        self.throttled = ThrottledLog(self.get_logger())
        self.guard = RunGuard(self, self.p['run_id'], self.throttled)
        self.ws: WorkSpace | None = None
        self.shortest = 0
        self.episode: int | None = None
        self.last_step = 0
        self.last_result: bytes | None = None     # the last move_result, as sent (CDR)
        self._last_stamp_ns = 0

        if self.source == 'topic':
            self.create_subscription(OccupancyGrid, 'map', self.on_external_map, QOS_LATCHED)
            self.map_pub = None
        else:
            self.map_pub = self.create_publisher(OccupancyGrid, 'map', QOS_LATCHED)
        self.goal_pub = self.create_publisher(PoseStamped, 'goal', QOS_LATCHED)
        self.event_pub = self.create_publisher(EpisodeEvent, 'episode_event', QOS_EVENTS)
        # the next scenario's START and map ahead, for vision and the planner only (not in
        # TOPICS: not recorded; common.PREVIEW_TOPICS, docs/architecture.md)
        self.preview_pub = self.create_publisher(EpisodeEvent, 'episode_preview', QOS_STEP)
        self.map_preview_pub = (self.create_publisher(OccupancyGrid, 'map_preview', QOS_STEP)
                                if self.map_pub is not None else None)
        self.pose_pub = self.create_publisher(PoseStamped, 'pose', QOS_STEP)
        self.result_pub = self.create_publisher(MoveResult, 'move_result', QOS_STEP)
        # the ring's move in and move_result out as CDR bytes (nodes/wire.py: no message
        # objects built per step)
        self.move_sub = self.create_subscription(MoveMsg, 'move', self.on_move, QOS_STEP,
                                                 raw=True)
        self._read_move = Reader(MOVE).read
        self._pack_result = Writer(MOVE_RESULT, run_id=self.guard.run_id).pack
        self.create_subscription(EpisodeResult, 'episode_result',
                                 self.on_episode_result, QOS_REPORT)
        self.create_service(StartEpisode, 'start_episode', self.on_start_episode)
        self._pose = PoseStamped()
        self._clock = self.get_clock()
        self._max_distance = self.p['max_move_distance']
        self._pose_check_at, self._pose_subscribed = 0.0, False
        # the next scenario's (index, shortest path, map message, previewed START), _prepare_next
        self._prepare: int | None = None
        self._held: tuple | None = None    # (episode, bytes): a first move that came early
        self._prepared: tuple | None = None
        self._goal: PoseStamped | None = None      # the started episode's goal, not yet sent
        self._started: EpisodeEvent | None = None  # the running episode's START message
        # a one-shot timer (re-armed per start; the EventsExecutor serves no guard conditions)
        self._prepare_timer = self.create_timer(PREPARE_DELAY, self._prepare_next,
                                                autostart=False)
        self._sim_time = bool(self.get_parameter('use_sim_time').value)
        self.add_post_set_parameters_callback(self._on_use_sim_time)
        if self.source == 'topic':
            self.get_logger().info('map_source topic: waiting for an OccupancyGrid on map')
        else:
            self.get_logger().info(f'loaded {len(self.scenarios)} scenarios from {path}')

    def _episode_stamp(self):
        """Return a strictly increasing stamp that names one episode start (map_load_time)."""
        ns = self.get_clock().now().nanoseconds
        ns = max(ns, self._last_stamp_ns + 1)
        self._last_stamp_ns = ns
        return Time(nanoseconds=ns).to_msg()

    def on_start_episode(self, req: StartEpisode.Request, resp: StartEpisode.Response):
        resp.count = len(self.scenarios)
        refused = self.guard.refusal('start_episode', req)
        if refused:
            resp.ok, resp.error = False, refused
            return resp
        try:
            if req.to_goal:
                sc, map_stamp = self._goal_scenario(req)
            elif req.index >= len(self.scenarios):
                raise BadInput(f'scenario index {req.index} is out of range: the file has '
                               f'{len(self.scenarios)} scenarios (0..{len(self.scenarios) - 1})')
            else:
                sc, map_stamp = self.scenarios[req.index], None
            prep, self._prepared = self._prepared, None
            if prep is None or prep[0] != (None if req.to_goal else int(req.index)):
                prep = None
            ended_at = self.get_clock().now().to_msg()     # the END's stamp: before the START's
            stamp = map_stamp if map_stamp is not None else self._episode_stamp()
            if self.map_pub is not None:
                # the map first (its own topic: vision pairs it with the START by the stamp),
                # so vision converts it while the END and START events are still on their way
                grid = prep[2] if prep is not None else self._map_msg(sc, None)
                grid.header.stamp = grid.info.map_load_time = stamp
                self.map_pub.publish(grid)
            if self.episode is not None:      # a new start ends the running episode
                self._publish_event(EpisodeEvent.END, ended_at)
            self.sc = sc
            self.ws = WorkSpace(sc)
            self.shortest = (prep[1] if prep is not None
                             else self._length(None if req.to_goal else int(req.index), sc))
            self.episode = int(req.index)
            self.last_step = 0
            self.last_result = None
            if prep is not None and prep[3] is not None:
                ev = prep[3]                # the preview's START (the same fields), stamped anew
                ev.header.stamp = stamp
            else:
                ev = self._event(EpisodeEvent.START, stamp)
            self.event_pub.publish(ev)      # vision starts sensing on map + START: those first
            self._pose_check_at = 0.0                         # asked afresh per episode
            if self._pose_wanted():                           # volatile (see on_move)
                self._send_pose(self._pose_msg(sc.start, stamp, self._pose))
            resp.ok = True
            resp.event = ev
            self._started = ev          # its END is this message again (_publish_event)
            # the latched goal (nobody in the ring reads it) and the next scenario's shortest
            # path and map follow once this answer is out (_prepare_next)
            self._goal = self._pose_msg(sc.goal, stamp, PoseStamped())
            self._prepare = (int(req.index) + 1 if not req.to_goal
                             and req.index + 1 < len(self.scenarios) else None)
            self._prepare_timer.reset()
            held, self._held = self._held, None
            if held is not None and held[0] == self.episode:
                self.on_move(held[1])       # its first move came before this start
        except (BadInput, ScenarioError) as exc:
            self.get_logger().error(f'rejected start_episode: {exc}')
            resp.ok = False
            resp.error = str(exc)
        except Exception as exc:  # noqa: BLE001 - the service must answer
            self.get_logger().error(f'start_episode failed: {type(exc).__name__}: {exc}')
            resp.ok = False
            resp.error = f'{type(exc).__name__}: {exc}'
        return resp

    @guarded('next episode')
    def _prepare_next(self) -> None:
        """
        Publish the goal, compute the next scenario's shortest path and map, preview it.

        Runs when the last episode's episode_result comes (the planner reports it while the
        recognizer classifies the episode started now: vision and the world have started
        it and are idle then), else once the episode's move PREPARE_AT_STEP is answered,
        else PREPARE_DELAY s after the start_episode answer: not in the steps' ring if it
        can be helped (at the 2nd step it slowed steps 2-4). Vision senses the next
        episode ahead from the preview (_publish_preview).
        """
        self._prepare_timer.cancel()
        goal, self._goal = self._goal, None
        if goal is not None:
            self.goal_pub.publish(goal)
        index, self._prepare = self._prepare, None
        if index is None or index >= len(self.scenarios):
            return
        sc = self.scenarios[index]
        grid = self._map_msg(sc, None) if self.map_pub is not None else None
        length = self._length(index, sc)
        ev = self._publish_preview(index, sc, length, grid) if grid is not None else None
        self._prepared = (index, length, grid, ev)
        if self._searched and None not in self.lengths:   # the file's last one searched
            self.keep_new_lengths()

    def _publish_preview(self, index: int, sc, shortest: int, grid: OccupancyGrid):
        """
        Publish scenario `index`'s START event and map as they will be, paired by a stamp.

        Vision senses the episode's structure view and step-0 flags from them ahead, and the
        planner classifies and runs its first move on those as soon as the running episode
        ends, without waiting for the start (docs/architecture.md). Returns the event: that
        episode's START is the same message, stamped anew.
        """
        stamp = self._episode_stamp()
        grid.header.stamp = grid.info.map_load_time = stamp
        self.map_preview_pub.publish(grid)
        ev = self._event(EpisodeEvent.START, stamp, sc=sc, episode=index, shortest=shortest)
        self.preview_pub.publish(ev)
        return ev

    def _length(self, index: int | None, sc) -> int:
        """Return the shortest path length of scenario `index` (None: a goal's), kept or found."""
        if index is not None and self.lengths[index] is not None:
            return self.lengths[index]
        n = shortest_path_length(sc.grid, sc.start, sc.goal)
        if index is not None:
            self.lengths[index] = n
            self._searched.append(index)
        return n

    def needs_search(self) -> bool:
        """Return True when an episode may search a shortest path (not every length is kept)."""
        return self.source != 'file' or None in self.lengths

    def keep_new_lengths(self) -> None:
        """Keep the lengths searched here for later runs (core.shortest.keep_lengths)."""
        done, self._searched = self._searched, []
        keep_lengths([self.scenarios[i] for i in done], [self.lengths[i] for i in done])

    @guarded('move')
    def on_move(self, data: bytes) -> None:
        msg = self._read_move(data)
        # the run id compared here first: the guard's call only for another run's (every step)
        if msg.run_id != self.guard.run_id and not self.guard.accepts('move', msg):
            return
        episode, step = msg.episode, msg.step     # read once: message fields are properties
        if self.ws is None or episode != self.episode:
            if step == 1 and self._prepared is not None and self._prepared[0] == episode:
                # the first move of the previewed episode, before its start_episode (the
                # planner sends it on the preview): applied once that start is done
                self._held = (episode, data)
                return
            self.throttled.warning(
                'stray move', f'dropped move (episode {episode}, step {step}): '
                f'current episode is {self.episode}')
            return
        if step == self.last_step and self.last_result is not None:
            self.get_logger().info(
                f're-sent move_result for episode {episode} step {step} (retry)')
            self.result_pub.publish(self.last_result)
            return
        if step != self.last_step + 1:
            self.throttled.warning(
                'out-of-order move', f'dropped out-of-order move (episode {episode}, step '
                                     f'{step}): '
                f'expected step {self.last_step + 1}')
            return
        move = msg_to_move(msg, max_distance=self._max_distance)
        outcome = self.ws.apply(move)
        self.last_step = step
        sec, nanosec = self._now()
        row, col = outcome.position
        # MoveResult's fields in order, packed (nodes/wire.py)
        res = self._pack_result(sec, nanosec, episode, step, move.direction, move.distance,
                                outcome.moved, outcome.collision, row, col,
                                outcome.reached_goal)
        self.last_result = res
        self.result_pub.publish(res)
        if self._pose_wanted():
            stamp = Time(seconds=sec, nanoseconds=nanosec).to_msg()
            self._send_pose(self._pose_msg(outcome.position, stamp, self._pose))
        if step == PREPARE_AT_STEP and (self._goal is not None or self._prepare is not None):
            self._prepare_next()        # the next scenario ahead, while this one runs

    def _pose_wanted(self) -> bool:
        """
        Tell whether anyone subscribes to the pose stream (asked of DDS at most every 0.2 s).

        The pose is volatile: with no subscriber (no recorder, viewer) nobody gets it, so
        the lock-step ring does not pay for the write; a subscriber that joins during an
        episode gets the poses from at most POSE_RECHECK seconds after it was matched
        (the recorder is matched before the first episode: recorder_ready).
        """
        now = time.monotonic()
        if now >= self._pose_check_at:
            self._pose_check_at = now + POSE_RECHECK
            self._pose_subscribed = self.pose_pub.get_subscription_count() > 0
        return self._pose_subscribed or bool(self.taps.get('pose'))

    def _send_pose(self, msg: PoseStamped) -> None:
        """Publish the pose (while subscribed) and give it to the in-process taps (live view)."""
        if self._pose_subscribed:
            self.pose_pub.publish(msg)
        for tap in self.taps.get('pose', ()):
            tap(msg)

    def _now(self) -> tuple[int, int]:
        """Return a step's stamp (sec, nanosec): the system clock, or the node's clock (sim)."""
        if self._sim_time:
            return divmod(self._clock.now().nanoseconds, 1_000_000_000)
        # what ROS time is without sim time, without rclpy's Time objects
        return divmod(time.time_ns(), 1_000_000_000)

    def _on_use_sim_time(self, params) -> None:
        for prm in params:
            if prm.name == 'use_sim_time':
                self._sim_time = bool(prm.value)

    # --- map frames and goal episodes ----------------------------------------
    def _frame(self, sc) -> MapFrame:
        """Return the map frame of `sc` (an inline one: the map at the `resolution` parameter)."""
        return (
            sc.frame
            if sc.frame is not None
            else MapFrame(self.res, 0.0, 0.0, tuple(sc.grid.shape))
        )

    def _pose_msg(self, cell, stamp, msg: PoseStamped) -> PoseStamped:
        if self.sc.frame is None:          # inline scenario: exactly as before map files
            return cell_to_pose(cell, self.ws.rows, resolution=self.res, frame_id=self.frame,
                                stamp=stamp, msg=msg)
        return frame_pose(self.sc.frame, cell, frame_id=self.frame, stamp=stamp, msg=msg)

    def _map_msg(self, sc, stamp) -> OccupancyGrid:
        if sc.frame is None:
            return grid_to_occupancy(
                sc.grid, frame_id=self.frame, resolution=self.res, stamp=stamp
            )
        f = sc.frame
        return grid_to_occupancy(
            to_map_grid(sc.grid, f.heading),
            frame_id=self.frame,
            resolution=f.resolution,
            stamp=stamp,
            origin=(f.origin_x, f.origin_y),
        )

    @guarded('map')
    def on_external_map(self, msg: OccupancyGrid) -> None:
        """map_source topic: keep the latest map (used from the next episode on)."""
        frame = occupancy_frame(msg)
        grid = occupancy_to_grid(msg, max_side=self.p['max_map_side'], unknown_is_obstacle=True)
        if self.ext_map is not None and self.ext_map[0].grid.shape != grid.shape:
            self.robot_map_cell = None          # another map: start again from start_x, start_y
        self.ext_map = (
            MapData(
                'the map topic',
                grid.astype(bool),
                frame.resolution,
                frame.origin_x,
                frame.origin_y,
            ),
            msg.info.map_load_time,
        )
        self.get_logger().info(f'map from topic: {grid.shape[1]} x {grid.shape[0]} cells at '
                               f'{frame.resolution} m, origin ({frame.origin_x}, '
                               f'{frame.origin_y})')

    def _goal_scenario(self, req):
        """Return the goal episode's Scenario: the current map and cell, the goal in metres."""
        if self.source == 'topic':
            if self.ext_map is None:
                raise BadInput('no map received on the map topic yet (map_source topic)')
            mp, stamp = self.ext_map  # its map_load_time pairs map and event in the vision node
        else:
            if not self.scenarios:
                raise BadInput('the scenario file has no scenarios')
            sc = self.sc if self.sc is not None else self.scenarios[0]
            f = self._frame(sc)
            mp = MapData(sc.name, to_map_grid(sc.grid, f.heading),
                         f.resolution, f.origin_x, f.origin_y)
            if self.ws is None:
                self.robot_map_cell = f.map_cell(sc.start)
            stamp = None
        base = MapFrame(mp.resolution, mp.origin_x, mp.origin_y, tuple(mp.grid.shape))
        if (
            self.ws is not None
            and self.sc is not None
            and self._frame(self.sc).map_shape == base.map_shape
        ):
            self.robot_map_cell = self._frame(self.sc).map_cell(
                self.ws.position)   # where it is now
        if self.robot_map_cell is None:
            self.robot_map_cell = base.map_cell_at(self.p['start_x'], self.p['start_y'])
        start_xy = base.metres(self.robot_map_cell)
        sc = scenario_on_map(f'goal-{req.index}', mp, list(start_xy), [req.goal_x, req.goal_y],
                             paradigm='goal', where='start_episode')
        return sc, stamp

    def _event(self, kind: int, stamp, sc=None, episode: int | None = None,
               shortest: int | None = None) -> EpisodeEvent:
        """Return the event of the running episode (or of scenario `sc`, episode `episode`)."""
        if sc is None:
            sc, episode, shortest = self.sc, self.episode, self.shortest
        rows, cols = sc.grid.shape
        ev = EpisodeEvent(
            event=kind,
            episode=episode,
            scenario=sc.name,
            paradigm=sc.paradigm,
            start_row=int(sc.start[0]),
            start_col=int(sc.start[1]),
            goal_row=int(sc.goal[0]),
            goal_col=int(sc.goal[1]),
            rows=int(rows),
            cols=int(cols),
            shortest_path=int(shortest),
        )
        f = self._frame(sc)
        ev.heading, ev.resolution = int(f.heading), float(f.resolution)
        ev.origin_x, ev.origin_y = float(f.origin_x), float(f.origin_y)
        ev.header.stamp = stamp
        ev.header.frame_id = self.frame
        return self.guard.stamp(ev)

    def _publish_event(self, kind: int, stamp=None) -> None:
        if stamp is None:
            stamp = self.get_clock().now().to_msg()
        ev = self._started
        if kind == EpisodeEvent.END and ev is not None and ev.episode == self.episode:
            # the running episode's START message, sent long ago, with the END's kind and stamp
            # (the same fields): not built again while the next episode's start waits for it
            ev.event, ev.header.stamp = kind, stamp
            self._started = None
        else:
            ev = self._event(kind, stamp)
        self.event_pub.publish(ev)
        if kind == EpisodeEvent.END:
            self.episode = None

    @guarded('episode_result')
    def on_episode_result(self, msg: EpisodeResult) -> None:
        """Publish the END event when the planner finished the episode (latched: none running)."""
        if not self.guard.accepts('episode_result', msg):
            return
        if self.ws is None or self.episode is None:
            return
        # a schedule's phase reports the index within its own file (nodes/schedule.py)
        if msg.index in (self.episode, self.episode - part_start(self.parts, self.episode)):
            self._publish_event(EpisodeEvent.END)
        elif self._goal is not None or self._prepare is not None:
            # the last episode's report: the planner sent it while the recognizer classifies
            # the episode started now, when vision and this node are idle
            self._prepare_next()


def main(args: list[str] | None = None) -> int:
    """`ros2 run artplan_ros world`: exit 0 on Ctrl-C/SIGTERM, 2 (one line) on a bad start."""
    stop = stop_on_signals()
    try:
        init_ros(args)
        node = WorldNode(stop)
        compose_guests(node, args)
    except StartupError as exc:
        node = None     # a guest refused: the world goes too (collected in the leave lock)
        return startup_failed('world', exc)
    try:
        # scipy (the shortest path of every start_episode) is imported in a thread while the
        # node spins and discovery runs, not at the first episode (which waits for it if early);
        # not at all when every length of the file is kept (0.25 s of CPU beside the start of
        # the other nodes; a goal's start_episode then imports it)
        if node.needs_search():
            threading.Thread(target=warm_up, name='warm-up', daemon=True).start()
        node.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.keep_new_lengths()
        node.destroy_node()
        rclpy.try_shutdown()
        gc.freeze()          # exit without the collector's last passes (common.stop_on_signals)
    return node.exit_code


if __name__ == '__main__':
    sys.exit(main())
