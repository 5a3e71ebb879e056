# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
planner: one robot's decision maker around core.Planner, driving the lock-step episode.

For each scenario index in order it calls the world's `start_episode`, waits
for the vision node's `structure_view` and step-0 `sensor_flags` of that
episode, asks the recognizer to `classify` the view, then runs the ring
(move k -> world -> move_result k -> vision -> sensor_flags k -> planner; the
flags carry move k's outcome, so the planner wakes once per step) until
core.Planner.decide returns None, and finally calls `commit_episode` and
publishes `episode_result`, `action_plan` and the executed `path`. The core
calls happen in exactly the order of engine.run_episode (docs/architecture.md),
so a seed gives the same episodes as the in-process engine. Between two
episodes of a scenario file the next one runs on its preview (the world's
START and map of it, vision's view and step-0 flags sensed ahead, all sent
during the last episode's steps): its `classify` goes out right behind the last
commit (`commit_first`: served after it, whose plan library the recall reads),
then its `start_episode`, and its first move as soon as the classify is
answered, while the world and vision start it; the last episode's report
(results line, path, episode_result) as soon as its commit is answered (after
that move if the classify was answered first), the next `action_plan` once that
move is out; the START is checked against the preview before the episode's
commit.
Without a whole preview the next `start_episode` goes out at the last decision
and the classify once its view and step-0 flags are here
(docs/architecture.md, the boundary between two episodes).

With `serve_goals` the planner runs no scenario file: it serves goals
(nodes/navigate.py: the `navigate` action and `goal_pose`), each one an
episode from the robot's current cell on the world's current map, run by the
same run_episode (so experience is used and updated as in scenario runs).

Every wait is bounded: a lost step is re-sent (the world and vision re-send
their cached answer for a repeated step), a service call is retried, and after
`max_retries` the planner gives up with a log line naming what it waited for
(exit code 1). Messages of another episode or step are dropped with a log line
(throttled), as are artplan messages of another run (nodes/isolation.py).

Resume (docs/architecture.md): at start the planner asks the recognizer which
episodes of its run, robot and phase are committed; it continues after the
last, with the random generator state committed with it, and appends any
committed result row its results file lacks. So a planner killed and started
again (bringup --respawn planner) ends with one result per scenario and the
episodes of an uninterrupted run. A commit refused for a stale ticket (the
recognizer was restarted between classify and commit) runs the episode again
from the random state it began with.
"""

from __future__ import annotations

from artplan_ros.nodes._signals import install_early

if __name__ == '__main__':
    install_early()     # before the slow imports: a signal now still gives exit 0

import gc  # noqa: I100 (after install_early on purpose)
import json
from pathlib import Path
import sys
import time

from artplan_msgs.msg import ActionPlan as ActionPlanMsg
from artplan_msgs.msg import EpisodeEvent
from artplan_msgs.msg import EpisodeResult as EpisodeResultMsg
from artplan_msgs.msg import Move as MoveMsg
from artplan_msgs.msg import SensorFlags
from artplan_msgs.srv import Classify, CommitEpisode, Resume, StartEpisode
from artplan_ros.convert import (cell_to_pose, event_frame, flags_to_step, frame_pose,
                                 msg_to_plan, msg_to_reading, msg_to_recognition,
                                 occupancy_to_grid, plan_to_msg, result_to_msg, view_robot_cell)
from artplan_ros.core.ledger import COMMIT_PENDING, rng_from_text, rng_to_text, STALE_TICKET
from artplan_ros.core.planner import PARAMETERS as PLANNER_PARAMETERS
from artplan_ros.core.planner import Planner
from artplan_ros.nodes.common import (ArtNode, guarded, init_ros, Param, QOS_EVENTS, QOS_LATCHED,
                                      QOS_REPORT, QOS_STEP, SPIN_PERIOD, startup_failed,
                                      StartupError, stop_on_signals, Stopped)
from artplan_ros.nodes.isolation import RUN_ID_PARAM, RunGuard, ThrottledLog
from artplan_ros.nodes.startup_trace import mark
from artplan_ros.nodes.wire import grid_stamp, MOVE, Reader, SENSOR_FLAGS, Writer
from nav_msgs.msg import OccupancyGrid
from nav_msgs.msg import Path as PathMsg
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.serialization import deserialize_message
from rclpy.task import Future
from std_msgs.msg import Empty

#: core.Planner keyword arguments, declared 1:1 as parameters (same names, defaults, ranges)
PLANNER_PARAMS = [Param(name, default, desc, lo, hi)
                  for name, (default, lo, hi, desc) in PLANNER_PARAMETERS.items()]


class GiveUp(Exception):
    """A bounded wait ran out of retries; the message names what was awaited."""


class StaleTicket(Exception):
    """The recognizer no longer knows the episode's classify ticket (it was restarted)."""


class PastEnd(Exception):
    """The scenario index is past the end of the world's file."""


class RestartEpisode(Exception):
    """A step got no answer after RESTART_AFTER sends (world or vision restarted): run it again."""


#: sends of one move before the episode is started again from its random state
RESTART_AFTER = 3

#: what an episode run on its preview must share with the world's START (_check_preview)
_EVENT_FIELDS = ('episode', 'scenario', 'paradigm', 'start_row', 'start_col', 'goal_row',
                 'goal_col', 'rows', 'cols', 'shortest_path', 'heading', 'resolution',
                 'origin_x', 'origin_y')

_now = time.monotonic


class Refused(GiveUp):
    """The world or the recognizer refused a request (fatal for a scenario file, not a goal)."""


def _key(stamp) -> tuple[int, int]:
    return int(stamp.sec), int(stamp.nanosec)


def _view(data: bytes) -> OccupancyGrid:
    """Return a structure view's message from its CDR bytes (on_view keeps the bytes)."""
    return deserialize_message(data, OccupancyGrid)


class _Ring:
    """One episode's lock-step ring: the move awaited, its sends, the cells walked so far."""

    __slots__ = ('index', 'planner', 'cells', 'target', 'class_id', 'data', 'step',
                 'sends', 'sent_at', 'done', 'error', 'finished', 'ahead')

    def __init__(self, index: int, planner: Planner, cells: list, target,
                 class_id: int) -> None:
        self.index, self.planner, self.cells, self.target = index, planner, cells, target
        self.class_id = class_id
        self.data = b''                 # the move awaited, as sent (CDR bytes: nodes/wire.py)
        self.step = self.sends = 0
        self.sent_at = 0.0
        self.done = False
        self.error: Exception | None = None
        self.finished = Future()        # done with the ring: the driver's spin returns then
        self.ahead: int | None = None   # the episode whose start goes out as this one ends

    def finish(self, error: Exception | None = None) -> None:
        """End the ring (the goal, the budget, an interrupted goal, or an error to raise)."""
        self.done, self.error = True, error
        if not self.finished.done():
            self.finished.set_result(True)


class PlannerNode(ArtNode):
    """Runs the scenario file through the graph, one lock-step episode at a time."""

    PARAMS = PLANNER_PARAMS + [
        Param('seed', -1, "seed of the planner's random generator; -1 = the local computer timer",
              -1, 2 ** 63 - 1),
        Param('phase', 'run', 'phase label of the episode results (train-organized, train-random, '
                              'test, run)'),
        Param('start_index', 0, "first scenario index of the world's file", 0, 1_000_000),
        Param('stop_index', -1, 'stop before this scenario index; -1 = run to the end of the file',
              -1, 1_000_000),
        Param('learn', True, 'working mode: the recognizer keeps learning while classifying'),
        Param('robot', '', 'robot name sent to the recognizer (fleet mode); empty = this '
                           'namespace'),
        Param('results_file', '', "append each episode's full result as a JSON line to this file"),
        Param('schedule_file', '', 'run the phases of this schedule (nodes/schedule.py: index '
                                   'ranges, seeds, knowledge files) instead of one phase; empty '
                                   '= one phase from start_index'),
        Param('exit_when_done', True, 'exit (code 0) after the last scenario; false = stay up'),
        Param('wait_for_recorder', False,
              "wait for the recorder's recorder_ready before the first episode"),
        Param('wait_for_live', False, "wait for the live node's live_ready before the first "
                                      'episode'),
        Param('serve_goals', False, 'serve the navigate action and goal_pose instead of running '
                                    'the '
              "scenario file: each goal is an episode from the robot's current pose"),
        Param('frame_id', 'map', 'frame of the path and pose messages'),
        Param('resolution', 1.0, "cell size in metres (as the world's) for the path poses of an "
                                 'episode '
              "whose event carries no resolution (the event's map frame wins)", 0.001, 1000.0),
        Param('startup_timeout', 60.0, 'seconds to wait for the world, vision, recognizer (and '
                                       'recorder)',
              0.1, 3600.0, live=True),
        Param('service_timeout', 5.0, 'seconds to wait for one service answer before retrying',
              0.01, 600.0, live=True),
        Param('step_timeout', 2.0, "seconds to wait for a step's sensor_flags (with its move "
                                   'result) '
              "(or an episode's structure view) before re-sending", 0.01, 600.0, live=True),
        Param('max_retries', 10, 'retries of one wait before the planner gives up (exit code 1)',
              0, 100000, live=True),
        RUN_ID_PARAM,
    ]

    def __init__(self, stop, **kw) -> None:
        super().__init__('planner', stop, **kw)
        self.planner = self._new_planner(self.p['seed'])
        self.phase = self.p['phase']       # the results' phase label (a schedule: per phase)
        self.index_offset = 0              # the world's index of the phase's first scenario
        self.robot = self.p['robot'] or self.get_namespace()
        self.throttled = ThrottledLog(self.get_logger())
        self.guard = RunGuard(self, self.p['run_id'], self.throttled)
        self.results_path = Path(self.p['results_file']) if self.p['results_file'] else None
        if self.results_path is not None:
            try:
                self.results_path.parent.mkdir(parents=True, exist_ok=True)
                self.results_path.open('a').close()
            except OSError as exc:
                raise StartupError(
                    f'cannot write results_file {self.results_path}: {exc}') from None

        self.move_pub = self.create_publisher(MoveMsg, 'move', QOS_STEP)
        self.plan_pub = self.create_publisher(ActionPlanMsg, 'action_plan', QOS_LATCHED)
        self.path_pub = self.create_publisher(PathMsg, 'path', QOS_REPORT)
        self.result_pub = self.create_publisher(EpisodeResultMsg, 'episode_result', QOS_REPORT)
        # the ring's sensor_flags in and move out as CDR bytes (nodes/wire.py: no message
        # objects built per step)
        self.flags_sub = self.create_subscription(
            SensorFlags, 'sensor_flags', self.on_flags, QOS_STEP, raw=True)
        self._read_flags = Reader(SENSOR_FLAGS).read
        # the structure views as CDR bytes: built as messages only when an episode starts
        # without its preview (_view); one run on its preview compares bytes (_check_preview)
        self.view_sub = self.create_subscription(
            OccupancyGrid, 'structure_view', self.on_view, QOS_LATCHED, raw=True)
        # the next episode ahead (common.PREVIEW_TOPICS): the world's START preview, vision's
        # view and step-0 flags sensed from it; the episode is classified and its first move
        # decided on them as soon as the running one ends (_classify_preview)
        self.previews: dict[int, EpisodeEvent] = {}             # episode -> preview event
        self.preview_views: dict[tuple[int, int], tuple] = {}    # stamp -> (view, bytes)
        self.preview_flags: dict[tuple[int, int], tuple] = {}   # stamp -> (flags, bytes)
        self.create_subscription(EpisodeEvent, 'episode_preview', self.on_preview, QOS_STEP)
        self.create_subscription(OccupancyGrid, 'structure_view_preview', self.on_preview_view,
                                 QOS_STEP, raw=True)
        self.create_subscription(SensorFlags, 'sensor_flags_preview', self.on_preview_flags,
                                 QOS_STEP, raw=True)
        # episode_event only for a phase's last episode (_watch_events): the world's END of
        # it is what the planner waits for before it stops; at every other episode boundary
        # an END and a START would wake this node while the next episode's start is on
        # the critical path (its START comes with the start_episode answer anyway)
        self._event_sub = None
        self.create_subscription(Empty, 'recorder_ready', self.on_recorder_ready, QOS_LATCHED)
        self.live_ready = False
        self.create_subscription(Empty, 'live_ready', self.on_live_ready, QOS_LATCHED)
        self.start_cli = self.create_client(StartEpisode, 'start_episode')
        self.classify_cli = self.create_client(Classify, 'classify')
        self.commit_cli = self.create_client(CommitEpisode, 'commit_episode')
        self.resume_cli = self.create_client(Resume, 'resume')

        # what the callbacks fill in for the driver loop
        self.episode = -1          # episode (scenario index) being run
        self.expect = -1           # step whose sensor_flags are awaited
        self.flags: SensorFlags | None = None
        self.views: dict[tuple[int, int], bytes] = {}     # episode stamp -> structure view
        self.starts0: dict[tuple[int, int], object] = {}    # stamp -> step-0 sensor_flags
        self.ended: set[int] = set()
        self.recorder_ready = False
        self._pack_move = Writer(MOVE, run_id=self.guard.run_id).pack
        self._ring: _Ring | None = None     # the running episode's steps (on_flags moves it)
        self.results: list = []
        self.timing = dict.fromkeys(('start', 'classify', 'steps', 'moves', 'commit+report'), 0.0)
        self._frame, self._rows = None, 0
        self._ahead = None          # (index, future): the next episode's start, sent ahead
        self._started = None        # (index, response, view, flags0): one _classify_early took
        self._classified = None     # (index, request, future): its classify, sent early
        self._previewed = None      # (index, event, view, flags bytes, start future): the
        #                             episode run on its preview (_check_preview)
        self._late_report = None    # the last episode's report, once the next first move is out
        self._count = 0             # the world's scenario count (its last start answer)
        self._preview = None        # (index, event, view, (flags, bytes), classify request)
        self._rng_text = (None, '')     # (state, rng_to_text): the state's text, made once
        self.on_preview_runs = 0    # episodes classified and started on their preview
        self._stop_at = -1          # the running phase's stop index (run_phase)
        self.goals = None
        self.schedule = None
        if self.p['schedule_file']:
            from artplan_ros.nodes.schedule import Schedule
            self.schedule = Schedule(self, self.p['schedule_file'])
        if self.p['serve_goals']:
            from artplan_ros.nodes.navigate import GoalServer
            self.goals = GoalServer(self, self.p['frame_id'])

    def _new_planner(self, seed: int) -> Planner:
        """Return a fresh core.Planner with the node's parameters (seed -1: the timer)."""
        try:
            return Planner(None if seed < 0 else seed,
                           **{p.name: self.p[p.name] for p in PLANNER_PARAMS})
        except (ValueError, TypeError) as exc:
            raise StartupError(f'planner parameters rejected: {exc}') from None

    def begin_phase(self, phase: str, seed: int, offset: int, results_file: str) -> None:
        """Start a schedule's phase: a fresh core planner, its label, index offset, results."""
        self.planner = self._new_planner(seed)
        self.phase, self.index_offset = phase, int(offset)
        self.results_path = Path(results_file) if results_file else None
        if self.results_path is not None:
            try:
                self.results_path.parent.mkdir(parents=True, exist_ok=True)
                self.results_path.open('a').close()
            except OSError as exc:
                raise GiveUp(f'cannot write results_file {self.results_path}: {exc}') from None

    # --- callbacks: keep only the awaited step -------------------------------
    @guarded('sensor_flags')
    def on_flags(self, data: bytes) -> None:
        msg = self._read_flags(data)
        # the run id compared here first: the guard's call only for another run's (every step)
        if msg.run_id != self.guard.run_id and not self.guard.accepts('sensor_flags', msg):
            return
        if msg.step == 0:               # a start's step 0, kept by its stamp (_check_preview)
            self.starts0[_key(msg.header.stamp)] = msg
            while len(self.starts0) > 4:
                self.starts0.pop(next(iter(self.starts0)))
            if msg.episode == self.episode:
                self.flags = msg
        elif msg.episode == self.episode and msg.step == self.expect:
            ring = self._ring
            if ring is None or ring.done:
                self.flags = msg
            else:
                self._advance(ring, msg)
        else:
            self.throttled.warning('stray sensor_flags',
                                   f'dropped sensor_flags (episode {msg.episode}, step '
                                   f'{msg.step}): '
                                   f'awaiting episode {self.episode} step {self.expect}')

    @guarded('structure_view')
    def on_view(self, data: bytes) -> None:
        self.views[grid_stamp(data)[0]] = bytes(data)
        while len(self.views) > 4:
            self.views.pop(next(iter(self.views)))

    def on_preview(self, msg: EpisodeEvent) -> None:
        if not self.guard.accepts('episode_preview', msg):
            return
        self.previews[int(msg.episode)] = msg
        while len(self.previews) > 2:
            self.previews.pop(next(iter(self.previews)))
        self._complete_preview()

    @guarded('structure_view_preview')
    def on_preview_view(self, data: bytes) -> None:
        key, stripped = grid_stamp(data)
        # a message: the classify request carries it (built here, during the steps)
        self.preview_views[key] = (deserialize_message(bytes(data), OccupancyGrid), stripped)
        while len(self.preview_views) > 2:
            self.preview_views.pop(next(iter(self.preview_views)))
        self._complete_preview()

    @guarded('sensor_flags_preview')
    def on_preview_flags(self, data: bytes) -> None:
        msg = self._read_flags(data)
        if msg.run_id != self.guard.run_id and not self.guard.accepts('sensor_flags_preview',
                                                                      msg):
            return
        self.preview_flags[_key(msg.header.stamp)] = (msg, bytes(data))
        while len(self.preview_flags) > 2:
            self.preview_flags.pop(next(iter(self.preview_flags)))
        self._complete_preview()

    def _complete_preview(self) -> None:
        """
        Take the newest preview once its event, view and step-0 flags are all here.

        Its classify request is built then, during the running episode's steps, so at
        the boundary only `commit_first` is set before it goes (_classify_preview).
        """
        for index, ev in self.previews.items():
            key = _key(ev.header.stamp)
            view, flags = self.preview_views.get(key), self.preview_flags.get(key)
            if view is None or flags is None:
                continue
            if flags[0].episode != index or flags[0].step != 0:
                continue
            del self.previews[index]
            self.preview_views.pop(key)
            self.preview_flags.pop(key)
            self._preview = (index, ev, view, flags,
                             self._classify_request(index, ev, view[0]))
            return

    def on_event(self, msg: EpisodeEvent) -> None:
        if not self.guard.accepts('episode_event', msg):
            return
        if msg.event == EpisodeEvent.END:
            self.ended.add(int(msg.episode))

    def _watch_events(self) -> None:
        """
        Subscribe to episode_event (transient local: the recent events come on matching).

        Created during a phase's last episode, so matching overlaps its steps.
        """
        if self._event_sub is None:
            self._event_sub = self.create_subscription(EpisodeEvent, 'episode_event',
                                                       self.on_event, QOS_EVENTS)

    def on_recorder_ready(self, _msg: Empty) -> None:
        self.recorder_ready = True

    def on_live_ready(self, _msg: Empty) -> None:
        self.live_ready = True

    # --- bounded waits ---------------------------------------------------------
    def _call(self, ex, client, req, what: str, sent=None):
        """
        Call a service, retrying on timeout; GiveUp after max_retries.

        `sent`: the first request's future when it was sent already (call_async).
        """
        for attempt in range(self.p['max_retries'] + 1):
            fut = sent if sent is not None and attempt == 0 else client.call_async(req)
            if self.spin_until_done(ex, fut, self.p['service_timeout']):
                return fut.result()
            client.remove_pending_request(fut)
            state = 'is not available' if not client.service_is_ready() else 'did not answer'
            self.get_logger().warning(
                f"waiting for {what}: service '{client.srv_name}' {state} after "
                f"{self.p['service_timeout']:.2f} s (attempt "
                f"{attempt + 1}/{self.p['max_retries'] + 1})")
        raise GiveUp(f"gave up on {what}: service '{client.srv_name}' gave no answer after "
                     f"{self.p['max_retries'] + 1} attempts of {self.p['service_timeout']:.2f} s")

    def _wait_startup(self, ex) -> None:
        """Wait (bounded) until the world, vision and recognizer (and recorder) are matched."""
        checks = {
            'world service start_episode': self.start_cli.service_is_ready,
            'recognizer service classify': self.classify_cli.service_is_ready,
            'recognizer service commit_episode': self.commit_cli.service_is_ready,
            'recognizer service resume': self.resume_cli.service_is_ready,
            'world subscribing to move': lambda: self.move_pub.get_subscription_count() > 0,
            'vision subscribing to move_result': lambda: self.count_subscribers('move_result') > 0,
            'vision publishing sensor_flags': lambda: self.flags_sub.get_publisher_count() > 0,
            'vision publishing structure_view': lambda: self.view_sub.get_publisher_count() > 0,
        }
        if self.p['wait_for_recorder']:
            checks['recorder_ready'] = lambda: self.recorder_ready
        if self.p['wait_for_live']:
            checks['live_ready'] = lambda: self.live_ready
        if self.schedule is not None:
            checks['recognizer service switch_knowledge'] = self.schedule.client.service_is_ready
        seen: set[str] = set()

        def missing() -> list[str]:
            out = [k for k, f in checks.items() if not f()]
            for k in checks.keys() - set(out) - seen:      # the start-up trace: when each came
                seen.add(k)
                mark(f"matched:{k.replace(' ', '_')}")
            return out
        if not self.spin_until(ex, lambda: not missing(), 1.0):
            self.get_logger().info(f"waiting for: {', '.join(missing())}")
            if not self.spin_until(ex, lambda: not missing(), self.p['startup_timeout']):
                raise GiveUp(f"gave up after {self.p['startup_timeout']:.1f} s waiting for: "
                             f"{', '.join(missing())}")
        mark('peers-matched')

    def _start(self, ex, index: int, request: StartEpisode.Request | None = None):
        """Call start_episode, then take the structure view and step-0 flags (again on timeout)."""
        started, self._started = self._started, None
        if started is not None and started[0] == index:     # _classify_early, _classify_preview
            return started[1:]
        ahead = self._take_start_ahead(index)
        pre, self._previewed = self._previewed, None
        if pre is not None and not pre[4].done():
            # its start served an attempt run on the preview (RestartEpisode): start anew
            self.start_cli.remove_pending_request(pre[4])
        for attempt in range(self.p['max_retries'] + 1):
            req = request or StartEpisode.Request(index=index)
            resp = self._answer_ahead(ex, ahead, index) if ahead is not None else None
            ahead = None
            if resp is None:
                self.episode, self.expect = index, 0
                self.flags = None
                req.run_id = self.guard.run_id
                resp = self._call(ex, self.start_cli, req, f'the world to start episode {index}')
            if not resp.ok:
                if not req.to_goal and index >= resp.count > 0:
                    raise PastEnd()
                raise Refused(f'world refused to start episode {index}: {resp.error}')
            ev = resp.event
            key = _key(ev.header.stamp)
            ready = lambda: (key in self.views and self.flags is not None  # noqa: E731
                             and _key(self.flags.header.stamp) == key)
            if self.spin_until(ex, ready, self.p['step_timeout']):
                self._count = int(resp.count)
                return ev, self._count, _view(self.views.pop(key)), self.flags
            self.get_logger().warning(
                f'waiting for vision: no structure_view / step-0 sensor_flags for episode {index} '
                f'after '
                f"{self.p['step_timeout']:.2f} s; restarting the episode (attempt {attempt + 1})")
        raise GiveUp(f'gave up on episode {index}: the vision node sent no structure view')

    def _start_ahead(self, index: int) -> None:
        """
        Send episode `index`'s start_episode now, before the last episode's commit is answered.

        The world and vision start it while the recognizer commits and the planner
        reports the last one (the world's START ends the last episode, as the
        episode_result would), so its structure view is here when _start asks for it.
        The next classify still waits for the commit's answer (the plan library
        it reads is the committed one): the episodes are those of a run without it.
        """
        self.episode, self.expect = index, 0     # its step-0 flags are kept when they arrive
        self.flags = None
        req = StartEpisode.Request(index=index, run_id=self.guard.run_id)
        self._ahead = (index, self.start_cli.call_async(req))

    def _classify_request(self, index: int, ev, view, commit_first: int = -1):
        return Classify.Request(episode=index, robot=self.robot, view=view, learn=self.p['learn'],
                                run_id=self.guard.run_id, phase=self.phase,
                                start_row=ev.start_row, start_col=ev.start_col,
                                goal_row=ev.goal_row, goal_col=ev.goal_col,
                                commit_first=commit_first)

    def _classify_early(self, ex, index: int) -> None:
        """
        Send the next episode's classify before episode `index`'s commit is answered.

        Once the next episode's start (sent ahead) has its structure view and step-0
        flags, its classify goes out with `commit_first=index`: the recognizer serves
        its requests one at a time in the order they came, so it commits `index` first
        and the recall reads the plan library with that commit in it, as in a run
        without the overlap; a classify that came first anyway is refused as 'commit
        pending' and asked again (_classify). It goes out whether or not the commit is
        answered by then: either way the classify is the next thing the ring waits for.
        """
        if self._ahead is None or self._ahead[0] != index + 1:
            return
        fut = self._ahead[1]
        got = {}

        def view_ready() -> bool:
            if not fut.done():
                return False
            resp = fut.result()
            if resp is None or not resp.ok:
                return True             # refused: the next episode's _start says why
            key = _key(resp.event.header.stamp)
            if (key in self.views and self.flags is not None
                    and _key(self.flags.header.stamp) == key):
                got['resp'], got['key'] = resp, key
                return True
            return False
        if not self.spin_until(ex, view_ready, self.p['service_timeout']) or not got:
            return
        resp = got['resp']
        view, flags0 = _view(self.views.pop(got['key'])), self.flags
        self._ahead = None
        self._count = int(resp.count)
        self._started = (index + 1, resp.event, self._count, view, flags0)
        req = self._classify_request(index + 1, resp.event, view, commit_first=index)
        self._classified = (index + 1, req, self.classify_cli.call_async(req))

    def _classify_preview(self, index: int) -> bool:
        """
        Send episode `index + 1`'s classify on its preview, right behind `index`'s commit.

        The world previews the next scenario's START and map while `index` runs and vision
        senses its structure view and step-0 flags ahead, so the classify goes out as the
        commit does, and the first move as soon as it is answered: the world and vision
        start the episode meanwhile (they hold a first move that comes before its start).
        It carries `commit_first=index` (served after that commit, whose plan library the
        recall reads, or refused as 'commit pending' and asked again: _classify). The
        START's event, view and step-0 flags must be the preview's (_check_preview).
        False when no whole preview of `index + 1` came (the episode starts as without).
        """
        pre = self._preview
        if pre is None or pre[0] != index + 1:
            return False
        self._preview = None
        _, ev, view, flags, req = pre
        req.commit_first = index
        self._classified = (index + 1, req, self.classify_cli.call_async(req))
        # the start after the classify: the world and vision start the episode while the
        # recognizer commits and classifies (a first move that comes first is held)
        if self._ahead is None or self._ahead[0] != index + 1:
            self._start_ahead(index + 1)
        self._started = (index + 1, ev, self._count, view[0], flags[0])
        self._previewed = (index + 1, ev, view[1], flags[1], self._ahead[1])  # its start's answer
        self._ahead = None
        self.on_preview_runs += 1
        return True

    def _check_preview(self, ex, index: int) -> None:
        """
        Check that episode `index`, run on its preview, is the episode the world started.

        The world's START (its start_episode answer), vision's structure view and step-0
        flags of it must be the preview's (the stamp aside): sensing is a pure function of
        the map and the start, so they are unless a node was restarted with other
        parameters or files, and then the planner stops (GiveUp) before the commit.
        """
        pre, self._previewed = self._previewed, None
        if pre is None or pre[0] != index:
            return
        _, ev0, view0, flags0, fut = pre
        differ = []
        if self.spin_until_done(ex, fut, self.p['service_timeout']):
            resp = fut.result()
            if not resp.ok:
                raise GiveUp(f'world refused episode {index}, run on its preview: {resp.error}')
            self._count = int(resp.count)
            ev = resp.event
            differ = [f for f in _EVENT_FIELDS if getattr(ev, f) != getattr(ev0, f)]
            key = _key(ev.header.stamp)
        else:       # its answer lost (Fast DDS can drop one): the START is vision's to check
            self.start_cli.remove_pending_request(fut)
            key = None
            self.get_logger().warning(f'episode {index} ran on its preview; the world sent no '
                                      'start_episode answer to check it by')
        if key is None:     # the newest start vision answered with
            key = next((k for k in reversed(self.starts0) if self.starts0[k].episode == index),
                       None)
        if key is not None and self.spin_until(
                ex, lambda: key in self.views and key in self.starts0, self.p['step_timeout']):
            view, real0 = self.views.pop(key), self.starts0.pop(key)
            if grid_stamp(view)[1] != view0:        # all but the two stamps
                differ.append('structure view')
            # the sensed fields and the outcome, after the header's stamp (the same frame_id)
            if tuple(real0)[1:] != tuple(self._read_flags(flags0))[1:]:
                differ.append('step-0 sensor_flags')
        else:
            self.get_logger().warning(f'episode {index} ran on its preview; vision sent no '
                                      'structure view / step-0 flags of its START to check')
        if differ:
            raise GiveUp(f'episode {index} ran on the preview of its start, and its START '
                         f"differs in {', '.join(differ)}: was the world or vision restarted "
                         'with other files or parameters?')

    def _drop_early(self) -> None:
        """Forget the next episode's early start and classify (this episode runs again)."""
        self._started = None
        self._previewed = None
        early, self._classified = self._classified, None
        if early is not None and not early[2].done():
            self.classify_cli.remove_pending_request(early[2])

    def _classify(self, ex, index: int, ev, view):
        """Classify episode `index`'s view (the early request when _classify_early sent one)."""
        what = f'the recognizer to classify episode {index}'
        early, self._classified = self._classified, None
        if early is not None and early[0] != index:
            if not early[2].done():
                self.classify_cli.remove_pending_request(early[2])
            early = None
        if early is None:
            return self._call(ex, self.classify_cli, self._classify_request(index, ev, view),
                              what)
        _, req, fut = early
        cres = self._call(ex, self.classify_cli, req, what, sent=fut)
        if not cres.ok and cres.error.startswith(COMMIT_PENDING):
            # it came before the commit it follows, which is answered now (the last episode
            # waited for it): asked again, it is served after that commit
            req.commit_first = -1
            cres = self._call(ex, self.classify_cli, req, what)
        return cres

    def _take_start_ahead(self, index: int):
        """Return the start_episode future sent ahead for `index`, dropping one for another."""
        ahead, self._ahead = self._ahead, None
        if ahead is None:
            return None
        if ahead[0] != index:           # an episode run again (stale ticket): not the one ahead
            if not ahead[1].done():
                self.start_cli.remove_pending_request(ahead[1])
            return None
        return ahead[1]

    def _answer_ahead(self, ex, fut, index: int):
        """Wait (bounded) for a start sent ahead; None when it got no answer (call it again)."""
        if self.spin_until(ex, fut.done, self.p['service_timeout']):
            return fut.result()
        self.start_cli.remove_pending_request(fut)
        self.get_logger().warning(f'waiting for the world to start episode {index}: no answer '
                                  f"after {self.p['service_timeout']:.2f} s; calling again")
        return None

    def _runs_next(self, index: int, count: int) -> bool:
        """Tell whether the scenario loop (run_phase) goes on with episode `index` after this."""
        stop_at = self._stop_at
        return (index < count and not (stop_at >= 0 and index >= stop_at)
                and not self.stop.is_set())

    # --- the lock-step ring ----------------------------------------------------
    def _advance(self, ring: '_Ring', flags: SensorFlags) -> None:
        """
        Take step k's sensor_flags in their callback: observe, decide and send move k+1 at once.

        The next move leaves from inside the callback, so a step costs no return
        through the executor before it is sent (the world and vision answer the
        same way). What the decision does not need waits until the move is out: the core's
        record of the step (Planner.record_step: reward and distance) and the
        ring's cell. An error (bad flags, a core error) ends the ring; _drive raises it.
        """
        try:
            planner = ring.planner
            outcome, reading = flags_to_step(flags)
            planner.observe(outcome, record=False)
            try:
                if ring.target is not None:
                    self._feedback(ring.target, ring.step, outcome.position, ring.class_id)
                    why = self.goals.interrupt()
                    if why:                 # preempted or canceled: the robot stops here
                        planner.stop_reason = why
                        ring.finish()
                        return
                move = planner.decide(reading)
                if move is None:
                    self._end_ring(ring)
                else:
                    self._send(ring, move)
            finally:
                planner.record_step()
                ring.cells.append(outcome.position)
        except Exception as exc:  # noqa: BLE001 - raised again by _drive, in the driver loop
            ring.finish(exc)

    def _end_ring(self, ring: '_Ring') -> None:
        """
        End the ring at its last decision; the next episode's start goes out at once.

        Sent from inside the last flags' callback (before the core's record of the step
        and the executor's return): the world and vision start the next episode while
        this one is finished and committed (_start_ahead).
        """
        ring.finish()
        pre = self._preview
        if ring.ahead is not None and (pre is None or pre[0] != ring.ahead):
            self._start_ahead(ring.ahead)       # else after its classify (_classify_preview)

    def _send(self, ring: '_Ring', move) -> None:
        """Send move k+1 of the ring and await its sensor_flags (which carry its outcome)."""
        ring.step += 1
        self.expect = ring.step
        # Move's fields in order (stamp 0, as the message's), packed (nodes/wire.py)
        ring.data = self._pack_move(0, 0, ring.index, ring.step, move.direction, move.distance)
        ring.sends = 1
        ring.sent_at = _now()
        self.move_pub.publish(ring.data)

    def _drive(self, ex, ring: '_Ring') -> None:
        """
        Spin until the ring is done (on_flags moves it); re-send a move whose flags are late.

        A move without its sensor_flags within step_timeout is sent again (the world and
        vision re-send their cached answer for a repeated step); after RESTART_AFTER sends
        the episode is started again (RestartEpisode), after max_retries the planner gives up.
        The executor runs the ring's callbacks until the ring is done or SPIN_PERIOD passed,
        without a return here after every step.
        """
        stop = self.stop
        while not ring.done:
            if stop.is_set():
                raise Stopped()
            ex.spin_until_future_complete(ring.finished, timeout_sec=SPIN_PERIOD)
            if ring.done or _now() - ring.sent_at < self.p['step_timeout']:
                continue
            n, episode, step = ring.sends, ring.index, ring.step    # the move as sent
            self.get_logger().warning(
                f'waiting for sensor_flags from vision (episode {episode}, step {step}) '
                f"after {self.p['step_timeout']:.2f} s; re-sending the move (attempt "
                f'{n})')
            if n >= RESTART_AFTER and n - 1 < self.p['max_retries']:
                raise RestartEpisode(f'no answer to move {step} of episode {episode} '
                                     f'after {n} sends (was the world or vision '
                                     f'restarted?)')
            if n > self.p['max_retries']:
                raise GiveUp(f'gave up on episode {episode} step {step}: no '
                             "sensor_flags from vision (with the world's move result)")
            ring.sends, ring.sent_at = n + 1, _now()
            self.move_pub.publish(ring.data)
        if ring.error is not None:
            raise ring.error

    # --- the episode loop ------------------------------------------------------
    def run(self, ex) -> None:
        if self.goals is not None:
            return self._serve_goals(ex)
        try:
            self._wait_startup(ex)
            if self.schedule is not None:
                self.schedule.run(ex)
            else:
                self.run_phase(ex, self.p['start_index'], self.p['stop_index'])
        except GiveUp as exc:
            self.get_logger().error(str(exc))
            self.exit_code = 1
            return
        if self.p['exit_when_done']:
            self.done = True
        else:
            super().run(ex)

    def run_phase(self, ex, start: int, stop_at: int) -> None:
        """Run the world's scenarios start..stop_at-1 (-1: to the end), after a resume."""
        index = max(start, self._resume(ex))
        self._stop_at = stop_at
        try:
            while not self.stop.is_set() and not (stop_at >= 0 and index >= stop_at):
                count = self._run_episode_again_if_stale(ex, index)
                if count is None:            # resumed past the end of the file
                    break
                index += 1
                if not self._runs_next(index, count):
                    break
        finally:
            self._flush_report()
        last = index - 1
        self._watch_events()
        self.spin_until(ex, lambda: last in self.ended, min(1.0, self.p['step_timeout']))
        self.destroy_subscription(self._event_sub)
        self._event_sub = None
        tm = self.timing
        rate = tm['moves'] / tm['steps'] if tm['steps'] > 0 else 0.0
        self.get_logger().info(
            f"finished {len(self.results)} episodes, {tm['moves']:.0f} moves; seconds in "
            f'start '
            f"{tm['start']:.2f}, classify {tm['classify']:.2f}, steps {tm['steps']:.2f} "
            f"({rate:.0f} steps/s), commit+report {tm['commit+report']:.2f}; "
            f'{self.on_preview_runs} episodes started on their preview')

    def _resume(self, ex) -> int:
        """
        Ask the recognizer what this run has committed; the scenario index to go on with.

        Restores the random generator state committed with the last episode and
        appends the committed result rows the results file lacks.
        """
        rr = self._call(
            ex,
            self.resume_cli,
            Resume.Request(run_id=self.guard.run_id, robot=self.robot, phase=self.phase),
            'the recognizer to say where to resume',
        )
        if not rr.ok:
            raise GiveUp(f'recognizer refused resume: {rr.error}')
        committed = [int(e) for e in rr.committed]
        if not committed:
            return 0
        try:
            rng_from_text(self.planner.rng, rr.rng_state)
        except ValueError as exc:
            raise GiveUp(f'cannot resume: {exc}') from None
        have = set()
        if self.results_path is not None:
            text = self.results_path.read_text(encoding='utf-8')
            # killed while writing a row: drop the torn end
            if text and not text.endswith('\n'):
                text = text[:text.rfind('\n') + 1]
                with self.results_path.open('r+', encoding='utf-8') as fh:
                    fh.truncate(len(text.encode('utf-8')))
            for line in text.splitlines():
                try:
                    row = json.loads(line)
                except ValueError:
                    continue
                if row.get('phase') == self.phase and isinstance(row.get('index'), int):
                    have.add(row['index'] + self.index_offset)     # the world's index
            missing = [row for e, row in zip(committed, rr.results) if e not in have and row]
            if missing:
                with self.results_path.open('a', encoding='utf-8') as fh:
                    fh.writelines(row + '\n' for row in missing)
        self.get_logger().warning(f'resuming after episode {committed[-1]}: {len(committed)} '
                                  f'episodes of '
                                  f'this run were committed before (a restart); '
                                  f'{len(committed) - len(have & set(committed))} result rows '
                                  f'restored; the memory of structures that the tries for a '
                                  f'shorter way use is not in the knowledge file and starts '
                                  f'empty (docs/paper-readings.md)')
        return committed[-1] + 1

    def _run_episode_again_if_stale(self, ex, index: int) -> int | None:
        """
        Run the episode; one whose commit is refused (stale ticket) again from its start state.

        The start state is the random generator and the robot's memory of structures: the
        refused attempt must leave no trace in what later episodes do.

        None when `index` is past the end of the world's file (a resume after the last episode).
        """
        for attempt in range(self.p['max_retries'] + 1):
            rng_before = self.planner.rng.getstate()
            memory_before = self.planner.memory_snapshot()
            try:
                return self.run_episode(ex, index)
            except (StaleTicket, RestartEpisode) as exc:
                self.planner.rng.setstate(rng_before)      # the episode again, as it began
                self.planner.restore_memory(memory_before)
                self.get_logger().warning(
                    f'{exc}; running episode {index} again (attempt {attempt + 1})')
            except PastEnd:
                return None
        raise GiveUp(f"gave up on episode {index}: started {self.p['max_retries'] + 1} times "
                     'without a commit')

    def _serve_goals(self, ex) -> None:
        """
        Serve goals: one episode per goal, until stopped.

        Goal mode: one episode per goal, until stopped (the action server's requests are
        served by the executor while the episode's waits spin).
        """
        from artplan_ros.nodes.navigate import result
        try:
            self._wait_startup(ex)
            self.get_logger().info('serving goals: navigate action and goal_pose')
            index = self.p['start_index']
            while not self.stop.is_set():
                if not self.spin_until(ex, lambda: self.goals.pending is not None, 1.0):
                    continue
                goal = self.goals.take()
                if goal.cancel_requested:
                    goal.finish(result(False, 0, None, 'canceled'))
                    continue
                p = goal.pose.pose.position
                req = StartEpisode.Request(index=index, to_goal=True,
                                           goal_x=float(p.x), goal_y=float(p.y))
                try:
                    res, path = self.run_episode(ex, index, request=req, target=goal)
                except (Refused, StaleTicket, RestartEpisode) as exc:
                    self.get_logger().error(f'goal ({p.x}, {p.y}) refused: {exc}')
                    goal.finish(result(False, 0, None, str(exc)))
                    continue
                index += 1
                goal.finish(result(res.reached_goal, res.path_length, path, res.stop_reason))
                self.goals.active = None
        except GiveUp as exc:
            self.get_logger().error(str(exc))
            self.exit_code = 1
            for g in (self.goals.active, self.goals.pending):     # tell the clients why
                if g is not None:
                    g.finish(result(False, 0, None, f'the planner stopped: {exc}'))
            self.spin_until(ex, lambda: False, 0.5)

    def _feedback(self, goal, step: int, cell, class_id: int) -> None:
        """Navigate feedback after a step: pose, step, recognised class, plan moves started."""
        from artplan_msgs.action import Navigate
        fb = Navigate.Feedback(step=int(step), class_id=int(class_id))
        fb.current_pose = self._cell_pose(cell, self.get_clock().now().to_msg())
        pl = self.planner
        if pl.plan is not None and pl.plan.moves:
            fb.plan_step = len(pl.plan.moves) - len(pl.queue)
        goal.feedback(fb)

    def run_episode(
        self, ex, index: int, request: StartEpisode.Request | None = None, target=None
    ):
        """
        Run one episode in the order of engine.run_episode.

        One episode in the order of engine.run_episode; returns the file's scenario count
        (a goal episode: its result and executed path, ended early when the goal is interrupted).
        """
        tm = self.timing
        t0 = time.perf_counter()
        ev, count, view, flags0 = self._start(ex, index, request)
        self._frame, self._rows = event_frame(ev), int(
            ev.rows)   # the world's map frame of this episode
        t1 = time.perf_counter()
        tm['start'] += t1 - t0
        # what the first decision reads besides the classify answer, converted while that
        # answer is on its way (the classify was sent as the view came: _classify_early)
        grid_view, view_robot = occupancy_to_grid(view), view_robot_cell(view)
        reading = msg_to_reading(flags0)
        start, goal = (ev.start_row, ev.start_col), (ev.goal_row, ev.goal_col)
        cres = self._classify(ex, index, ev, view)
        if not cres.ok:
            raise Refused(f'recognizer refused episode {index}: {cres.error}')
        recognition = msg_to_recognition(cres.recognition)
        plan = msg_to_plan(cres.plan) if cres.has_plan else None
        planner = self.planner
        planner.begin_episode(start, goal, recognition, plan, view=grid_view,
                              view_robot=view_robot)
        t2 = time.perf_counter()
        tm['classify'] += t2 - t1
        ring = _Ring(index, planner, [start], target, recognition.class_id)
        if target is None and self._runs_next(index + 1, count):
            ring.ahead = index + 1
        elif target is None:
            self._watch_events()        # the phase's last episode: its END is awaited
        self._ring = ring
        try:
            move = planner.decide(reading)
            if move is None:
                self._end_ring(ring)
            else:
                self._send(ring, move)
            # the recalled plan (latched, for viewers and bags) once the first move is out: its
            # publishing overlaps that step's round trip instead of delaying it
            plan_msg = self.guard.stamp(plan_to_msg(plan, recognition.class_id))
            plan_msg.header.stamp = self.get_clock().now().to_msg()
            plan_msg.header.frame_id = self.p['frame_id']
            self.plan_pub.publish(plan_msg)
            self._flush_report()
            self._drive(ex, ring)
        finally:
            self._ring = None
            if self.episode == index:   # else the next one's start is out: its step 0 awaited
                self.expect = -1
        self._check_preview(ex, index)
        cells, step, frame = ring.cells, ring.step, self._frame
        t3 = time.perf_counter()
        tm['steps'] += t3 - t2
        tm['moves'] += step
        # the next episode's start went out with the last decision (_end_ring): the world and
        # vision start it while this one is finished and committed
        runs_next = ring.ahead is not None
        summary, new_plan = planner.finish()

        row = summary.to_result(
            index - self.index_offset,
            self.phase,
            ev.scenario,
            ev.paradigm,
            recognition,
            0.0,
            0,
            int(ev.shortest_path),
        ).to_dict()  # k and N: the recognizer's
        creq = CommitEpisode.Request(
            episode=index,
            robot=self.robot,
            class_id=recognition.class_id,
            has_plan=new_plan is not None,
            path_length=summary.path_length,
            reached_goal=summary.reached_goal,
            plan_failed=summary.plan_failed_at is not None,
            run_id=self.guard.run_id,
            phase=self.phase,
            ticket=cres.ticket,
            rng_state=self._rng_state_text(),
            result_json=json.dumps(row),
        )
        if new_plan is not None:
            creq.plan = self.guard.stamp(plan_to_msg(new_plan))
        sent = self.commit_cli.call_async(creq)
        if runs_next and not self._classify_preview(index):
            if self._ahead is None:
                self._start_ahead(index + 1)
            self._classify_early(ex, index)
        cm = self._call(ex, self.commit_cli, creq, f'the recognizer to commit episode {index}',
                        sent=sent)
        if not cm.ok:
            self._drop_early()
            if cm.error.startswith(STALE_TICKET):
                raise StaleTicket(f'recognizer refused to commit episode {index}: {cm.error}')
            raise Refused(f'recognizer refused to commit episode {index}: {cm.error}')
        result = summary.to_result(index - self.index_offset, self.phase, ev.scenario,
                                   ev.paradigm, recognition,
                                   cm.knowledge_level, cm.n_classes, int(ev.shortest_path))
        # reported at once: the next episode's classify (sent right behind this commit) is
        # being answered (the world prepares the next preview when this episode_result
        # comes); when that answer is here already, the next first move goes first
        # (_flush_report)
        report = (result, cells, int(ev.rows), frame, not runs_next)
        early = self._classified
        path = None
        if runs_next and early is not None and early[2].done():
            self._late_report = report
        else:
            path = self._report(*report)
        tm['commit+report'] += time.perf_counter() - t3
        if target is not None:
            return result, path
        return count

    def _rng_state_text(self) -> str:
        """
        Return the random generator's state as text (ledger.rng_to_text), made once per state.

        Most episodes draw no random number, so the state committed is the last one's:
        its JSON text (625 words, 0.1-0.15 ms) is not made again.
        """
        state = self.planner.rng.getstate()
        if state != self._rng_text[0]:
            self._rng_text = (state, rng_to_text(self.planner.rng))
        return self._rng_text[1]

    def _flush_report(self) -> None:
        """Write the last episode's report if it waited for this episode's first move."""
        report, self._late_report = self._late_report, None
        if report is not None:
            self._report(*report)

    def _cell_pose(self, cell, stamp):
        """Return a ring cell as a PoseStamped in metres on the event's map frame (as world)."""
        if self._frame is None:
            return cell_to_pose(cell, self._rows, resolution=self.p['resolution'],
                                frame_id=self.p['frame_id'], stamp=stamp)
        return frame_pose(self._frame, cell, frame_id=self.p['frame_id'], stamp=stamp)

    def _report(self, result, cells, rows: int, frame, need_path: bool = True):
        """
        Results file line, episode_result and the executed path (returned).

        Without `need_path` the path is built only while someone subscribes to it (it is
        volatile: with nobody matched nobody would get it, as the world's pose stream).
        """
        self.results.append(result)
        if self.results_path is not None:
            with self.results_path.open('a', encoding='utf-8') as fh:
                fh.write(json.dumps(result.to_dict()) + '\n')
        if len(self.results) == 1:
            mark('first-episode')
        now = self.get_clock().now().to_msg()
        msg = self.guard.stamp(result_to_msg(result))
        msg.header.stamp = now
        if not need_path and self.path_pub.get_subscription_count() == 0:
            self.result_pub.publish(msg)
            return None
        path = PathMsg()
        path.header.stamp = now
        path.header.frame_id = self.p['frame_id']
        if frame is None:
            path.poses = [
                cell_to_pose(
                    c,
                    rows,
                    resolution=self.p['resolution'],
                    frame_id=self.p['frame_id'],
                    stamp=now,
                )
                for c in cells
            ]
        else:
            path.poses = [frame_pose(
                frame, c, frame_id=self.p['frame_id'], stamp=now) for c in cells]
        self.path_pub.publish(path)
        self.result_pub.publish(msg)
        return path


def main(args: list[str] | None = None) -> int:
    """`ros2 run artplan_ros planner`: exit 0 after Ctrl-C/SIGTERM, 2 (one line) on a bad start."""
    stop = stop_on_signals()
    try:
        init_ros(args)
        node = PlannerNode(stop)
    except StartupError as exc:
        return startup_failed('planner', exc)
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
