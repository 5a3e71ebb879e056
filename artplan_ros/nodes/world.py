"""world: the work-space simulator around core.WorkSpace.

Loads the scenario file, starts an episode per `start_episode` request
(publishing the latched map and goal, the start pose and an EpisodeEvent),
applies each `move` (a move stops at contact; a collision is reported) and
answers with `move_result` + `pose`. Moves carry (episode, step) counters: a
repeated step re-sends the cached result (the planner's retry), any other
stale or out-of-order move is dropped with a log line.

The map's `info.map_load_time` and the EpisodeEvent's header stamp are the same
"episode stamp", so the vision node can pair an episode with its map without
relying on the order of two topics.
"""

from __future__ import annotations

from artplan_ros.nodes._signals import install_early

if __name__ == "__main__":
    install_early()     # before the slow imports: a signal now still gives exit 0

import gc
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from artplan_msgs.msg import EpisodeEvent, EpisodeResult, Move as MoveMsg, MoveResult
from artplan_msgs.srv import StartEpisode
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid
from rclpy.time import Time

from artplan_ros.convert import cell_to_pose, grid_to_occupancy, msg_to_move, outcome_to_msg
from artplan_ros.core.scenarios import ScenarioError, load_scenarios
from artplan_ros.core.shortest import shortest_path_length
from artplan_ros.core.workspace import WorkSpace
from artplan_ros.nodes.common import (
    QOS_EVENTS, QOS_LATCHED, QOS_REPORT, QOS_STEP, ArtNode, BadInput, Param, StartupError, guarded,
    init_ros, startup_failed, stop_on_signals)
from artplan_ros.nodes.isolation import RUN_ID_PARAM, RunGuard, ThrottledLog


class WorldNode(ArtNode):
    """Holds the scenarios and the current WorkSpace; serves start_episode, applies moves."""

    PARAMS = [
        Param("scenario_file", "", "scenario YAML file (the planning core's format); required"),
        Param("frame_id", "map", "frame of the map, pose and goal messages"),
        Param("resolution", 1.0, "cell size in metres in the published map and poses", 0.001, 1000.0),
        Param("max_move_distance", 256, "largest move distance (cells) accepted from a Move", 1, 65535),
        RUN_ID_PARAM,
    ]

    def __init__(self, stop, **kw) -> None:
        super().__init__("world", stop, **kw)
        path = self.p["scenario_file"]
        if not path:
            raise StartupError("parameter 'scenario_file' is empty: give the scenario YAML file")
        try:
            self.scenarios = load_scenarios(path)
        except ScenarioError as exc:
            raise StartupError(f"cannot load scenario file: {exc}") from None
        self.frame = self.p["frame_id"]
        self.res = self.p["resolution"]
        self.throttled = ThrottledLog(self.get_logger())
        self.guard = RunGuard(self, self.p["run_id"], self.throttled)
        self.ws: WorkSpace | None = None
        self.shortest = 0
        self.episode: int | None = None
        self.last_step = 0
        self.last_result: MoveResult | None = None
        self._last_stamp_ns = 0

        self.map_pub = self.create_publisher(OccupancyGrid, "map", QOS_LATCHED)
        self.goal_pub = self.create_publisher(PoseStamped, "goal", QOS_LATCHED)
        self.event_pub = self.create_publisher(EpisodeEvent, "episode_event", QOS_EVENTS)
        self.pose_pub = self.create_publisher(PoseStamped, "pose", QOS_STEP)
        self.result_pub = self.create_publisher(MoveResult, "move_result", QOS_STEP)
        self.move_sub = self.create_subscription(MoveMsg, "move", self.on_move, QOS_STEP)
        self.create_subscription(EpisodeResult, "episode_result", self.on_episode_result, QOS_REPORT)
        self.create_service(StartEpisode, "start_episode", self.on_start_episode)
        self._pose = PoseStamped()
        self._result = self.guard.stamp(MoveResult())
        self.get_logger().info(f"loaded {len(self.scenarios)} scenarios from {path}")

    def _episode_stamp(self):
        """A strictly increasing stamp that names one episode start (map_load_time)."""
        ns = self.get_clock().now().nanoseconds
        ns = max(ns, self._last_stamp_ns + 1)
        self._last_stamp_ns = ns
        return Time(nanoseconds=ns).to_msg()

    def on_start_episode(self, req: StartEpisode.Request, resp: StartEpisode.Response):
        resp.count = len(self.scenarios)
        refused = self.guard.refusal("start_episode", req)
        if refused:
            resp.ok, resp.error = False, refused
            return resp
        try:
            if req.index >= len(self.scenarios):
                raise BadInput(f"scenario index {req.index} is out of range: the file has "
                               f"{len(self.scenarios)} scenarios (0..{len(self.scenarios) - 1})")
            if self.episode is not None:      # a new start ends the running episode
                self._publish_event(EpisodeEvent.END)
            sc = self.scenarios[req.index]
            self.ws = WorkSpace(sc)
            self.shortest = shortest_path_length(sc.grid, sc.start, sc.goal)
            self.episode = int(req.index)
            self.last_step = 0
            self.last_result = None
            stamp = self._episode_stamp()
            ev = self._event(EpisodeEvent.START, stamp)
            self.map_pub.publish(grid_to_occupancy(self.ws.grid, frame_id=self.frame,
                                                   resolution=self.res, stamp=stamp))
            self.goal_pub.publish(cell_to_pose(sc.goal, self.ws.rows, resolution=self.res,
                                               frame_id=self.frame, stamp=stamp))
            self.pose_pub.publish(cell_to_pose(sc.start, self.ws.rows, resolution=self.res,
                                               frame_id=self.frame, stamp=stamp, msg=self._pose))
            self.event_pub.publish(ev)
            resp.ok = True
            resp.event = ev
        except BadInput as exc:
            self.get_logger().error(f"rejected start_episode: {exc}")
            resp.ok = False
            resp.error = str(exc)
        except Exception as exc:  # noqa: BLE001 - the service must answer
            self.get_logger().error(f"start_episode failed: {type(exc).__name__}: {exc}")
            resp.ok = False
            resp.error = f"{type(exc).__name__}: {exc}"
        return resp

    @guarded("move")
    def on_move(self, msg: MoveMsg) -> None:
        if not self.guard.accepts("move", msg):
            return
        if self.ws is None or msg.episode != self.episode:
            self.throttled.warning(
                "stray move", f"dropped move (episode {msg.episode}, step {msg.step}): "
                f"current episode is {self.episode}")
            return
        if msg.step == self.last_step and self.last_result is not None:
            self.get_logger().info(f"re-sent move_result for episode {msg.episode} step {msg.step} (retry)")
            self.result_pub.publish(self.last_result)
            return
        if msg.step != self.last_step + 1:
            self.throttled.warning(
                "out-of-order move", f"dropped out-of-order move (episode {msg.episode}, step {msg.step}): "
                f"expected step {self.last_step + 1}")
            return
        move = msg_to_move(msg, max_distance=self.p["max_move_distance"])
        outcome = self.ws.apply(move)
        self.last_step = msg.step
        stamp = self.get_clock().now().to_msg()
        res = outcome_to_msg(outcome, msg.episode, msg.step, msg=self._result)
        res.header.stamp = stamp
        self.last_result = res
        self.result_pub.publish(res)
        self.pose_pub.publish(cell_to_pose(outcome.position, self.ws.rows, resolution=self.res,
                                           frame_id=self.frame, stamp=stamp, msg=self._pose))

    def _event(self, kind: int, stamp) -> EpisodeEvent:
        sc = self.scenarios[self.episode]
        ev = EpisodeEvent(event=kind, episode=self.episode, scenario=sc.name,
                          paradigm=sc.paradigm, start_row=int(sc.start[0]), start_col=int(sc.start[1]),
                          goal_row=int(sc.goal[0]), goal_col=int(sc.goal[1]),
                          rows=int(self.ws.rows), cols=int(self.ws.cols),
                          shortest_path=int(self.shortest))
        ev.header.stamp = stamp
        ev.header.frame_id = self.frame
        return self.guard.stamp(ev)

    def _publish_event(self, kind: int) -> None:
        self.event_pub.publish(self._event(kind, self.get_clock().now().to_msg()))
        if kind == EpisodeEvent.END:
            self.episode = None

    @guarded("episode_result")
    def on_episode_result(self, msg: EpisodeResult) -> None:
        """The planner finished the episode: publish the END event (latched: no episode running)."""
        if not self.guard.accepts("episode_result", msg):
            return
        if self.ws is not None and msg.index == self.episode:
            self._publish_event(EpisodeEvent.END)


def main(args: list[str] | None = None) -> int:
    """`ros2 run artplan_ros world`: exit 0 after Ctrl-C/SIGTERM, 2 with one line if it cannot start."""
    stop = stop_on_signals()
    try:
        init_ros(args)
        node = WorldNode(stop)
    except StartupError as exc:
        return startup_failed("world", exc)
    try:
        node.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        gc.freeze()          # exit without the collector's last passes (common.stop_on_signals)
    return node.exit_code


if __name__ == "__main__":
    sys.exit(main())
