# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
vision: the simulated vision sensor around core.VisionSensor.

At each episode start (a START EpisodeEvent paired with the map of the same
episode stamp, `info.map_load_time`) it publishes the robot-relative
`structure_view` (the ART input) and the step-0 `sensor_flags`; after each
`move_result` (episode e, step k) it publishes `sensor_flags` (e, k) sensed at
the robot's new cell, with the move's outcome copied in (so the planner needs
only `sensor_flags`: one wake-up per step). A repeated step re-sends the cached
flags (the planner's retry), older steps and other episodes are dropped with a log line. Sensing is
a pure function of the map and the cell, so a restarted vision node resumes
from the latched map and event.

From the world's preview of the next episode (`episode_preview`, `map_preview`)
it senses that episode's view and step-0 flags ahead and publishes them on
`structure_view_preview` / `sensor_flags_preview` for the planner; the START
then re-sends what was sensed. A step-1 `move_result` of that episode that
comes before its START is held and answered once it has started.

On a map-file or goal episode the event's heading turns the map into the robot
frame (core.mapframe) before sensing; an external map's unknown cells (-1) are
obstacles, as the world reads them (the world's own maps hold only 0 and 100).
"""

from __future__ import annotations

from artplan_ros.nodes._signals import install_early

if __name__ == '__main__':
    install_early()     # before the slow imports: a signal now still gives exit 0

import gc  # noqa: I100 (after install_early on purpose)
import inspect
import sys

from artplan_msgs.msg import EpisodeEvent, MoveResult, SensorFlags
from artplan_ros.convert import MAX_GRID_SIDE, occupancy_to_grid, view_to_msg
from artplan_ros.core.mapframe import to_robot_grid
from artplan_ros.core.vision import VIEW_DEFAULTS, VisionSensor
from artplan_ros.nodes.common import (ArtNode, BadInput, guarded, init_ros, Param, QOS_EVENTS,
                                      QOS_LATCHED, QOS_STEP, startup_failed, StartupError,
                                      stop_on_signals)
from artplan_ros.nodes.isolation import RUN_ID_PARAM, RunGuard, ThrottledLog
from artplan_ros.nodes.wire import MOVE_RESULT, Reader, SENSOR_FLAGS, Writer
from nav_msgs.msg import OccupancyGrid
import rclpy
from rclpy.executors import ExternalShutdownException

_SENSOR_DOC = {
    'near_range': (
        'near sensor loop: obstacle flag when an obstacle is within this many cells',
        1,
        64,
    ),
    'far_range': ('far sensor loop: look-ahead in cells; free_* counts are capped at it', 1, 64),
    'view_rows': ('rows of the robot-relative structure view (the ART input matrix n)', 1, 256),
    'view_cols': ('columns of the structure view (m)', 1, 256),
    'rows_behind': ('rows of the structure view behind the robot', 0, 255),
    'outside': ('value of structure-view cells outside the map (0 free, 1 obstacle)', 0, 1),
}


def _sensor_params() -> list[Param]:
    """Return the keywords of VisionSensor 1:1 as parameters (defaults from its signature)."""
    sig = inspect.signature(VisionSensor.__init__)
    out = []
    for name, prm in sig.parameters.items():
        if name == 'self':
            continue
        desc, lo, hi = _SENSOR_DOC.get(name, (f'VisionSensor {name}', None, None))
        out.append(Param(name, VIEW_DEFAULTS.get(name, prm.default), desc, lo, hi))
    return out


#: the VisionSensor keyword arguments, declared 1:1 as parameters
SENSOR_PARAMS = _sensor_params()


def _stamp_key(t) -> tuple[int, int]:
    return int(t.sec), int(t.nanosec)


def _map_key(msg: OccupancyGrid) -> tuple:
    """Return a map's cells and size (what sensing reads of it)."""
    return bytes(memoryview(msg.data).cast('B')), int(msg.info.width), int(msg.info.height)


def _sensed_key(ev: EpisodeEvent, map_key: tuple) -> tuple:
    """Return what an episode's sensing depends on: the map's cells and size, start, heading."""
    return map_key + (int(ev.start_row), int(ev.start_col), int(ev.heading) % 4, int(ev.rows),
                      int(ev.cols), int(ev.episode))


class VisionNode(ArtNode):
    """Keeps the current episode's grid and answers each move result with sensor flags."""

    PARAMS = SENSOR_PARAMS + [
        Param('view_frame_id', 'base_link', 'frame of the structure view (robot-relative)'),
        Param(
            'max_grid_side', MAX_GRID_SIDE, 'largest map side accepted from the map topic', 1, 4096
        ),
        RUN_ID_PARAM,
    ]

    def __init__(self, stop, **kw) -> None:
        super().__init__('vision', stop, **kw)
        try:
            self.sensor = VisionSensor(**{p.name: self.p[p.name] for p in SENSOR_PARAMS})
        except ValueError as exc:
            raise StartupError(f'vision sensor parameters rejected: {exc} '
                               f"(near_range={self.p['near_range']}, "
                               f"far_range={self.p['far_range']}, "
                               f"view_rows={self.p['view_rows']}, "
                               f"rows_behind={self.p['rows_behind']})") from None
        self.throttled = ThrottledLog(self.get_logger())
        self.guard = RunGuard(self, self.p['run_id'], self.throttled)
        # episode stamp -> (map key, grid or None when sensed ahead, message) of the latest maps
        self.maps: dict[tuple[int, int], tuple] = {}
        self.pending: EpisodeEvent | None = None
        self.grid = None
        self.rows: list | None = None
        self.shape = (0, 0)             # the grid's (rows, cols)
        self.episode: int | None = None
        self.last_step = -1
        self.last_flags: bytes | None = None     # the last sensor_flags, as sent (CDR)
        self.flags_pub = self.create_publisher(SensorFlags, 'sensor_flags', QOS_STEP)
        self.view_pub = self.create_publisher(OccupancyGrid, 'structure_view', QOS_LATCHED)
        # the next episode sensed ahead from the world's preview (common.PREVIEW_TOPICS: for
        # the planner only, not recorded): its view and step-0 flags, kept for its START
        self.preview_maps: dict[tuple[int, int], OccupancyGrid] = {}
        self.preview_event: EpisodeEvent | None = None
        self.ahead: dict[tuple, tuple] = {}     # _sensed_key -> (grid, rows, view msg, reading)
        self.held: bytes | None = None          # a step-1 move_result before its START
        self.view_preview_pub = self.create_publisher(OccupancyGrid, 'structure_view_preview',
                                                      QOS_STEP)
        self.flags_preview_pub = self.create_publisher(SensorFlags, 'sensor_flags_preview',
                                                       QOS_STEP)
        self.create_subscription(OccupancyGrid, 'map_preview', self.on_map_preview, QOS_STEP)
        self.create_subscription(EpisodeEvent, 'episode_preview', self.on_preview, QOS_STEP)
        self.create_subscription(OccupancyGrid, 'map', self.on_map, QOS_LATCHED)
        self.create_subscription(EpisodeEvent, 'episode_event', self.on_event, QOS_EVENTS)
        # the ring's move_result in and sensor_flags out as CDR bytes (nodes/wire.py: no
        # message objects built per step)
        self.result_sub = self.create_subscription(
            MoveResult, 'move_result', self.on_move_result, QOS_STEP, raw=True)
        self._read_result = Reader(MOVE_RESULT).read
        self._pack_flags = Writer(SENSOR_FLAGS, run_id=self.guard.run_id).pack
        self._view_msg = OccupancyGrid()

    @guarded('map')
    def on_map(self, msg: OccupancyGrid) -> None:
        # converted (and so checked) now, unless the map was sensed ahead: its preview's
        key = _map_key(msg)
        grid = None if any(k[:3] == key for k in self.ahead) else occupancy_to_grid(
            msg, max_side=self.p['max_grid_side'], unknown_is_obstacle=True)
        self.maps[_stamp_key(msg.info.map_load_time)] = (key, grid, msg)
        while len(self.maps) > 4:
            self.maps.pop(next(iter(self.maps)))
        self._try_activate()

    @guarded('map_preview')
    def on_map_preview(self, msg: OccupancyGrid) -> None:
        self.preview_maps[_stamp_key(msg.info.map_load_time)] = msg
        while len(self.preview_maps) > 4:
            self.preview_maps.pop(next(iter(self.preview_maps)))
        self._sense_ahead()

    @guarded('episode_preview')
    def on_preview(self, msg: EpisodeEvent) -> None:
        if not self.guard.accepts('episode_preview', msg):
            return
        self.preview_event = msg
        self._sense_ahead()

    def _sense_ahead(self) -> None:
        """
        Sense a previewed episode's start now: its structure view and step-0 reading.

        They go out on structure_view_preview and sensor_flags_preview (the preview's
        stamp, the episode's index), so the planner can classify the episode and decide
        its first move as soon as the running one ends; they are kept by what sensing
        depends on (_sensed_key), so the episode's real START and map, published by the
        world as always, find them and publish the same at once. Sensing is a pure
        function of the map and the cell: what is kept is what the START would sense.
        """
        ev = self.preview_event
        if ev is None:
            return
        msg = self.preview_maps.pop(_stamp_key(ev.header.stamp), None)
        if msg is None:
            return                      # its map has not come yet
        self.preview_event = None
        grid, rows = self._episode_grid(ev, occupancy_to_grid(
            msg, max_side=self.p['max_grid_side'], unknown_is_obstacle=True))
        start = (int(ev.start_row), int(ev.start_col))
        view = view_to_msg(self.sensor.structure_view(grid, start), self.sensor.robot_cell,
                           frame_id=self.p['view_frame_id'], stamp=ev.header.stamp)
        reading = self.sensor.sense(rows, start)
        self.ahead[_sensed_key(ev, _map_key(msg))] = (grid, rows, view, reading)
        while len(self.ahead) > 2:
            self.ahead.pop(next(iter(self.ahead)))
        self.view_preview_pub.publish(view)     # the START publishes it again, stamped anew
        self.flags_preview_pub.publish(
            self._flags_bytes(int(ev.episode), 0, reading, ev.header.stamp))

    @guarded('episode_event')
    def on_event(self, msg: EpisodeEvent) -> None:
        if not self.guard.accepts('episode_event', msg):
            return
        if msg.event == EpisodeEvent.START:
            self.pending = msg
            self._try_activate()
        elif msg.event == EpisodeEvent.END:
            if msg.episode == self.episode:
                self.episode = None
                self.grid = None
        else:
            raise BadInput(f'unknown episode event kind {msg.event} (0 start, 1 end)')

    def _try_activate(self) -> None:
        ev = self.pending
        if ev is None:
            return
        got = self.maps.get(_stamp_key(ev.header.stamp))
        if got is None:
            return                      # the map of this episode has not arrived yet
        self.pending = None
        start = (int(ev.start_row), int(ev.start_col))
        map_key, grid, msg = got
        sensed = self.ahead.pop(_sensed_key(ev, map_key), None)
        if sensed is not None:          # sensed ahead from the world's preview: the same
            grid, rows, view, reading = sensed
            view.header.stamp = view.info.map_load_time = ev.header.stamp
        else:
            if grid is None:            # sensed ahead for another start: converted now
                grid = occupancy_to_grid(msg, max_side=self.p['max_grid_side'],
                                         unknown_is_obstacle=True)
            grid, rows = self._episode_grid(ev, grid)
            view = view_to_msg(
                self.sensor.structure_view(grid, start),
                self.sensor.robot_cell,
                frame_id=self.p['view_frame_id'],
                stamp=ev.header.stamp,
                msg=self._view_msg,     # every field set anew; serialized by the publish
            )
            reading = None
        self.grid = grid
        self.rows = rows                # what sense reads each step (lists: faster by cell)
        self.shape = grid.shape
        self.episode = int(ev.episode)
        self.view_pub.publish(view)
        self.last_step = -1
        self._publish_flags(0, start, ev.header.stamp, reading=reading)
        held, self.held = self.held, None
        if held is not None:
            self.on_move_result(held)   # step 1 came before this START (sent on the preview)

    def _episode_grid(self, ev: EpisodeEvent, grid) -> tuple:
        """Return the episode's robot-frame grid and its rows as lists; BadInput if unfit."""
        if ev.heading % 4:
            grid = to_robot_grid(grid, ev.heading)
        rows, cols = grid.shape
        if (ev.rows, ev.cols) != (rows, cols) or not (
            0 <= ev.start_row < rows and 0 <= ev.start_col < cols
        ):
            raise BadInput(f'episode {ev.episode}: start ({ev.start_row}, {ev.start_col}) or size '
                           f'{ev.rows} x {ev.cols} does not fit the {rows} x {cols} map')
        return grid, grid.tolist()       # the rows: what sense reads each step (faster by cell)

    def _publish_flags(self, step: int, cell: tuple[int, int], stamp, outcome=None,
                       reading=None) -> None:
        """
        Sense at `cell` and publish step `step`'s sensor_flags (the reading, then the move).

        `outcome`: the move_result it follows (its move's outcome is copied in), None at step 0.
        `reading`: the reading at `cell` when it was sensed ahead (_sense_ahead).
        """
        if reading is None:
            reading = self.sensor.sense(self.rows, cell)
        msg = self._flags_bytes(self.episode, step, reading, stamp, outcome)
        self.last_step = step
        self.last_flags = msg
        self.flags_pub.publish(msg)

    def _flags_bytes(self, episode: int, step: int, r, stamp, outcome=None) -> bytes:
        """Return a sensor_flags message as CDR bytes: reading `r`, the move's `outcome`."""
        if outcome is None:
            direction = requested = moved = 0
            collision = reached = False
        else:
            direction, requested, moved = outcome.direction, outcome.requested, outcome.moved
            collision, reached = outcome.collision, outcome.reached_goal
        row, col = r.position
        # SensorFlags' fields in order, packed (nodes/wire.py)
        return self._pack_flags(
            stamp.sec, stamp.nanosec, episode, step, row, col,
            r.front, r.left, r.right, r.back, r.far_front, r.far_left, r.far_right, r.far_back,
            r.free_front, r.free_left, r.free_right, r.free_back, r.near_range, r.far_range,
            direction, requested, moved, collision, reached)

    def _coming(self, episode: int) -> bool:
        """Tell whether `episode` is the one whose START is awaited or was sensed ahead."""
        if self.pending is not None and self.pending.episode == episode:
            return True
        return any(key[-1] == episode for key in self.ahead)

    @guarded('move_result')
    def on_move_result(self, data: bytes) -> None:
        msg = self._read_result(data)
        # each field is read once: a message field is a Python property (every step counts)
        if msg.run_id != self.guard.run_id and not self.guard.accepts('move_result', msg):
            return
        episode, step = msg.episode, msg.step
        if self.grid is None or episode != self.episode:
            if step == 1 and self._coming(episode):
                self.held = data        # the planner's first move on the preview: answered
                return                  # once the episode's START is here (_try_activate)
            self.throttled.warning('stray move_result', f'dropped move_result (episode '
                                                        f'{episode}, step {step}): '
                                   f'current episode is {self.episode}')
            return
        last = self.last_step
        if step == last and self.last_flags is not None:
            self.get_logger().info(
                f're-sent sensor_flags for episode {episode} step {step} (retry)')
            self.flags_pub.publish(self.last_flags)
            return
        if step < last:
            self.throttled.warning('stale move_result', f'dropped stale move_result (episode '
                                                        f'{episode}, step {step}): '
                                   f'already at step {last}')
            return
        if step > last + 1:
            self.get_logger().warning(f'move_result jumped from step {last} to '
                                      f'{step} '
                                      '(missed messages or a restart); sensing at the reported '
                                      'cell')
        row, col = msg.row, msg.col
        rows, cols = self.shape
        if not (0 <= row < rows and 0 <= col < cols):
            raise BadInput(
                f'move_result cell ({row}, {col}) is outside the {rows} x {cols} map')
        self._publish_flags(step, (row, col), msg.header.stamp, msg)   # message ints


def main(args: list[str] | None = None) -> int:
    """`ros2 run artplan_ros vision`: exit 0 on Ctrl-C/SIGTERM, 2 (one line) on a bad start."""
    stop = stop_on_signals()
    try:
        init_ros(args)
        node = VisionNode(stop)
    except StartupError as exc:
        return startup_failed('vision', exc)
    try:
        node.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        gc.freeze()          # exit without the collector's last passes (common.stop_on_signals)
    return node.exit_code


if __name__ == '__main__':
    sys.exit(main())
