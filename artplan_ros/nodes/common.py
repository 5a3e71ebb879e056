# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Shared plumbing for the artplan nodes: QoS, topic table, parameters, signals, spinning.

Every node program is a thin adapter around a core object. This module keeps
what they share in one place so the nodes stay short:

- the topic table (`TOPICS`): name, message type and offered QoS of every topic
  the graph publishes; the recorder records exactly these, the README documents them;
- `Param` / `declare_params`: every tunable is a declared ROS parameter with a
  description and a range; an out-of-range value at start-up becomes a
  `StartupError` (exit code 2), at run time a rejected SetParameters result;
- `make_executor` / `ArtNode.spin`: rclpy's EventsExecutor (public API), the
  lock-step ring's speed without a wait-set rebuild per message;
  `stop_on_signals` / `init_ros` / `startup_failed`: the pieces of every node's
  main() (SIGINT and SIGTERM end the spin loop and the process exits 0; a
  start-up error is one line and exit code 2);
- `guarded`: callbacks never crash a node on bad input; they log what was wrong.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
import faulthandler
import fcntl
import functools
import gc
import importlib
import math
import os
from pathlib import Path
import signal
import sys
import tempfile
import threading
import time
from typing import Any, Callable

from artplan_ros.errors import BadInput, StartupError
from artplan_ros.nodes import _signals
from artplan_ros.nodes.startup_trace import mark
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)
import rclpy
from rclpy.exceptions import (InvalidParameterTypeException, InvalidParameterValueException,
                              ParameterException)
from rclpy.executors import SingleThreadedExecutor
from rclpy.logging import get_logger
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

# ---------------------------------------------------------------------------
# QoS

#: Latched state: the work-space map, the goal, the current episode event, the
#: structure view and the active plan. Reliable + transient-local depth 1, so a
#: subscriber that joins late (RViz, a restarted vision node, the recorder)
#: still receives the current value.
QOS_LATCHED = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: Episode start/end events: reliable + transient-local, depth 10 (not 1: an END
#: is followed at once by the next START, and depth 1 would let the START
#: overwrite the END before a slow reader such as the recorder has it). A late
#: joiner gets the recent events, the last of them is the current state.
QOS_EVENTS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: The lock-step ring (move, move_result, sensor_flags) and the pose stream.
#: Reliable so no step is lost; volatile because a stale step is useless
#: (the planner retries a step that timed out).
QOS_STEP = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)

#: Per-episode reports (episode_result, path, recognition): reliable, volatile,
#: a deep queue so a slow subscriber or the recorder misses none.
QOS_REPORT = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=100,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


@dataclass(frozen=True)
class Topic:
    """One topic of the graph: relative name, ROS type name, offered QoS, who publishes it."""

    name: str
    type: str  # noqa: A003 (a ROS type name, e.g. "nav_msgs/msg/OccupancyGrid")
    qos: QoSProfile
    publisher: str
    meaning: str


#: Every topic the graph publishes (relative names; a namespace moves them all).
TOPICS: tuple[Topic, ...] = (
    Topic('map', 'nav_msgs/msg/OccupancyGrid', QOS_LATCHED, 'world',
          'the n x m binary work space of the current scenario (sec. 3.2), 100 = obstacle'),
    Topic('goal', 'geometry_msgs/msg/PoseStamped', QOS_LATCHED, 'world',
          'the goal state g'),
    Topic('pose', 'geometry_msgs/msg/PoseStamped', QOS_STEP, 'world',
          'the robot state s(t) after each move'),
    Topic('episode_event', 'artplan_msgs/msg/EpisodeEvent', QOS_EVENTS, 'world',
          'start / end of an episode (one scenario)'),
    Topic('move_result', 'artplan_msgs/msg/MoveResult', QOS_STEP, 'world',
          'the new state s(t+1) after action a; collision = the move stopped at contact'),
    Topic('sensor_flags', 'artplan_msgs/msg/SensorFlags', QOS_STEP, 'vision',
          "the two sensor loops' obstacle flags at s(t+1)"),
    Topic('structure_view', 'nav_msgs/msg/OccupancyGrid', QOS_LATCHED, 'vision',
          'the robot-relative binary structure matrix, the ART input vector'),
    Topic('move', 'artplan_msgs/msg/Move', QOS_STEP, 'planner',
          'action a in A(s): lm(d), rm(d), fm(d) or bm(d)'),
    Topic('action_plan', 'artplan_msgs/msg/ActionPlan', QOS_LATCHED, 'planner',
          'the active action plan Pl of the recognised class (empty: no plan, search)'),
    Topic('path', 'nav_msgs/msg/Path', QOS_REPORT, 'planner',
          'the executed path of the episode'),
    Topic('episode_result', 'artplan_msgs/msg/EpisodeResult', QOS_REPORT, 'planner',
          "one episode's outcome: path length, reward U, class, knowledge level k, N"),
    Topic('recognition', 'artplan_msgs/msg/Recognition', QOS_REPORT, 'recognizer',
          "the ART network's answer: class theta, choice T, new class, N"),
)

TOPIC_BY_NAME = {t.name: t for t in TOPICS}

#: The next episode ahead, between the nodes only (not recorded, not for viewers): the world
#: previews the next scenario's START and map while an episode runs, vision senses its view
#: and step-0 flags from them, and the planner classifies and starts that episode on them as
#: the running one ends (docs/architecture.md, the boundary between two episodes).
PREVIEW_TOPICS: tuple[Topic, ...] = (
    Topic('episode_preview', 'artplan_msgs/msg/EpisodeEvent', QOS_STEP, 'world',
          "the next scenario's START event as it will be (its stamp pairs it with its map)"),
    Topic('map_preview', 'nav_msgs/msg/OccupancyGrid', QOS_STEP, 'world',
          "the next scenario's map as it will be published on map"),
    Topic('structure_view_preview', 'nav_msgs/msg/OccupancyGrid', QOS_STEP, 'vision',
          "the next episode's structure view, sensed ahead from the preview"),
    Topic('sensor_flags_preview', 'artplan_msgs/msg/SensorFlags', QOS_STEP, 'vision',
          "the next episode's step-0 sensor_flags, sensed ahead from the preview"),
)


def msg_class(type_name: str):
    """'nav_msgs/msg/OccupancyGrid' -> the generated Python class."""
    pkg, kind, name = type_name.split('/')
    return getattr(importlib.import_module(f'{pkg}.{kind}'), name)


#: Services: name -> (type, server, client, meaning).
SERVICES = {
    'start_episode': ('artplan_msgs/srv/StartEpisode', 'world', 'planner',
                      'load scenario i and start an episode'),
    'classify': ('artplan_msgs/srv/Classify', 'recognizer', 'planner',
                 'recognise the structure view (ART, working mode keeps learning); returns the '
                 "class's plan"),
    'commit_episode': ('artplan_msgs/srv/CommitEpisode', 'recognizer', 'planner',
                       "offer the episode's plan to the plan library and update k (with "
                       "classify's ticket)"),
    'resume': ('artplan_msgs/srv/Resume', 'recognizer', 'planner',
               "the episodes a (re)started planner's run has committed and its random state"),
    'switch_knowledge': ('artplan_msgs/srv/SwitchKnowledge', 'recognizer', 'planner',
                         'between the phases of one graph run: save the experience, then work '
                         'on another knowledge file'),
}


# ---------------------------------------------------------------------------
# Parameters


@dataclass(frozen=True)
class Param:
    """
    A declared parameter: default (its type fixes the parameter type), description, range.

    `live` parameters (timeouts, logging) may be changed at run time and apply
    at once; the others fix the node's core object and are rejected at run time
    with the reason (restart the node to change them).
    """

    name: str
    default: Any
    description: str
    lo: float | int | None = None
    hi: float | int | None = None
    live: bool = False

    def descriptor(self) -> ParameterDescriptor:
        d = ParameterDescriptor(name=self.name, description=self.description)
        if isinstance(self.default, bool):
            d.type = ParameterType.PARAMETER_BOOL
        elif isinstance(self.default, int):
            d.type = ParameterType.PARAMETER_INTEGER
            if self.lo is not None or self.hi is not None:
                d.integer_range = [IntegerRange(
                    from_value=int(self.lo if self.lo is not None else -(2 ** 62)),
                    to_value=int(self.hi if self.hi is not None else 2 ** 62), step=1)]
            rng = f' [{self.lo}, {self.hi}]'
            d.additional_constraints = 'integer in' + rng
        elif isinstance(self.default, float):
            d.type = ParameterType.PARAMETER_DOUBLE
            if self.lo is not None or self.hi is not None:
                d.floating_point_range = [FloatingPointRange(
                    from_value=float(self.lo if self.lo is not None else -1e300),
                    to_value=float(self.hi if self.hi is not None else 1e300), step=0.0)]
            d.additional_constraints = f'floating point in [{self.lo}, {self.hi}]'
        elif isinstance(self.default, str):
            d.type = ParameterType.PARAMETER_STRING
        else:
            raise TypeError(f'unsupported parameter default for {self.name}: {self.default!r}')
        return d


_TYPE_WORDS = {
    bool: 'a boolean (true/false)',
    int: 'an integer',
    float: 'a floating point number (write 1.0, not 1)',
    str: 'a string',
}


def declare_params(node: Node, specs: list[Param]) -> dict[str, Any]:
    """Declare `specs` on `node` and return their values; bad overrides raise StartupError."""
    values: dict[str, Any] = {}
    for spec in specs:
        try:
            value = node.declare_parameter(spec.name, spec.default, spec.descriptor()).value
        except InvalidParameterValueException as exc:
            raise StartupError(f"parameter '{spec.name}' rejected: {_reason(exc)}") from None
        except (InvalidParameterTypeException, ParameterException, TypeError) as exc:
            raise StartupError(
                f"parameter '{spec.name}' must be {_TYPE_WORDS[type(spec.default)]}: {exc}"
            ) from None
        if isinstance(value, float) and not math.isfinite(value):
            raise StartupError(f"parameter '{spec.name}' must be finite, got {value}")
        values[spec.name] = value
    by_name = {s.name: s for s in specs}

    def on_set(params):  # runtime changes: ranges were already checked by rclpy
        for p in params:
            spec = by_name.get(p.name)
            if spec is None:
                continue
            if not spec.live:
                return SetParametersResult(
                    successful=False,
                    reason=f"parameter '{p.name}' is fixed once the node has started; "
                           'restart the node (or pass it in the params file) to change it')
            if isinstance(p.value, float) and not math.isfinite(p.value):
                return SetParametersResult(successful=False, reason=f"parameter '{p.name}' must "
                                                                    f'be finite')
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)
    return values


def _reason(exc: Exception) -> str:
    text = str(exc)
    return text.split('Reason: ', 1)[1] if 'Reason: ' in text else text


#: the recorder's and the live node's grace before their ready announcement (ReadyAnnouncer)
READY_GRACE = Param('ready_grace', 0.1, 'seconds to wait after all topics matched before '
                    "announcing ready (lets the publishers' side of the match settle)", 0.0, 10.0)


def check(cond: bool, message: str) -> None:
    """Raise StartupError(message) unless `cond` (start-up validation beyond ranges)."""
    if not cond:
        raise StartupError(message)


# ---------------------------------------------------------------------------
# Callbacks, stopping, spinning


#: The one timeout every spin_once call uses: the longest a stop request
#: (SIGINT/SIGTERM, see stop_on_signals) waits to be seen, and the granularity
#: of every bounded wait (deadlines are checked between spin_once calls).
SPIN_PERIOD = 0.1


class Stopped(Exception):
    """Raised inside a long wait when SIGINT/SIGTERM asked the node to stop."""


def guarded(what: str):
    """Decorate a callback so bad input or a bug is logged (naming `what`) instead of crashing."""

    def deco(fn: Callable) -> Callable:
        @functools.wraps(fn)
        def wrapper(self, *args, **kwargs):
            try:
                return fn(self, *args, **kwargs)
            except Stopped:
                raise
            except BadInput as exc:
                self.get_logger().error(f'rejected {what}: {exc}')
            except Exception as exc:  # noqa: BLE001 - a node must keep serving
                self.get_logger().error(
                    f'error while handling {what}: {type(exc).__name__}: {exc}')
            return None
        return wrapper
    return deco


class ArtNode(Node):
    """Base of the artplan nodes: declared parameters, stop flag, spinning and a clean stop."""

    #: set by the subclass: the node's parameters
    PARAMS: list[Param] = []
    #: topics this node hands to its taps (see `taps`), not only to DDS
    TAPPED: tuple[str, ...] = ()

    def __init__(self, name: str, stop: threading.Event, **kwargs) -> None:
        super().__init__(name, **kwargs)
        self.stop = stop
        self.done = False          # set to end the spin loop normally
        self.exit_code = 0
        self.p = declare_params(self, self.PARAMS)
        self.add_post_set_parameters_callback(self._post_set)
        #: nodes composed into this process (compose_guests): spun by this node's executor,
        #: stopped and destroyed with it
        self.guests: list[ArtNode] = []
        #: in-process consumers of a topic this node publishes, by topic name (a composed live
        #: view): the node calls each with every message of the topic (those of TAPPED)
        self.taps: dict[str, list[Callable[[Any], None]]] = {}

    def _post_set(self, params) -> None:
        for prm in params:
            if prm.name in self.p:
                self.p[prm.name] = prm.value
                self.on_live_param(prm.name, prm.value)

    def on_live_param(self, name: str, value: Any) -> None:
        """Take a live parameter that changed at run time (a hook for subclasses)."""

    def on_shutdown(self) -> None:
        """Close files and save state once the spin loop ended (a hook for subclasses)."""

    def spin(self) -> None:
        """
        Spin this node (make_executor) until stopped or done, then stop cleanly.

        `run` is the node's loop; `on_shutdown` runs after it whatever happened,
        and the executor is shut down before the caller destroys the node, so
        no wait set still holds the node's entities then. A StartupError found
        while running (a file that cannot be written) gives exit code 2.
        """
        executor = make_executor(self.context)
        executor.add_node(self)
        for guest in self.guests:
            executor.add_node(guest)
        mark('spinning')
        # what start-up built (modules, numba, rclpy, the scenarios) is kept for good: frozen, the
        # collector's passes while running walk only what the run allocates (an unfrozen full
        # pass in the recognizer took up to 50 ms, in the middle of an episode)
        gc.freeze()
        try:
            self.run(executor)
        except Stopped:
            pass
        except StartupError as exc:
            print(f'[{self.get_name()}] error: {exc}', file=sys.stderr, flush=True)
            self.exit_code = 2
        finally:
            try:
                for guest in self.guests:
                    guest.on_shutdown()
                self.on_shutdown()
            finally:
                # the executor lets go of the node's entities before destroy_node, which
                # otherwise can wait for them (destroy_when_not_in_use)
                for guest in self.guests:
                    executor.remove_node(guest)
                executor.remove_node(self)
                executor.shutdown(timeout_sec=1.0)

    def destroy_node(self) -> None:
        """
        Destroy the node (and its guests) while no other node of the domain leaves.

        One turn of the leave lock for the whole process: its nodes share one DDS
        participant (one per context).
        """
        with leaving_graph(self.context.get_domain_id(), self.get_logger()):
            for guest in self.guests:
                Node.destroy_node(guest)
            super().destroy_node()

    def run(self, executor: SingleThreadedExecutor) -> None:
        """
        Spin until stopped; subclasses with a driver loop override this.

        The executor runs the callbacks for SPIN_PERIOD at a time (a future that never
        completes), not one callback per call: a lock-step message is then handled
        without a return to this loop in between (spin_once cost 10-20 us a step here).
        """
        never = Future()
        while not self.stop.is_set() and not self.done:
            executor.spin_until_future_complete(never, timeout_sec=SPIN_PERIOD)

    def spin_until(self, executor: SingleThreadedExecutor, predicate: Callable[[], bool],
                   timeout: float) -> bool:
        """
        Spin until `predicate()` is true (True) or `timeout` seconds pass (False).

        Raises Stopped when a signal asked the node to stop, so no wait outlives Ctrl-C.
        Every wait uses SPIN_PERIOD (see there); the deadline is checked between waits.
        """
        if predicate():
            return True
        deadline = _now() + timeout
        stop = self.stop
        while True:
            if stop.is_set():
                raise Stopped()
            if _now() >= deadline:
                return predicate()
            executor.spin_once(timeout_sec=SPIN_PERIOD)
            if predicate():
                return True

    def spin_until_done(self, executor, future, timeout: float) -> bool:
        """
        Spin until `future` is done (True) or `timeout` seconds pass (False).

        spin_until with `future.done` as the predicate, but the executor runs the events
        that come meanwhile without a return to Python after each (EventsExecutor's own
        spin_until_future_complete: a service answer awaited at an episode boundary, with
        a start answer and two vision messages before it, came 0.1-0.4 ms sooner).
        Raises Stopped when a signal asked the node to stop; waits last SPIN_PERIOD at most.
        """
        deadline = _now() + timeout
        stop = self.stop
        while not future.done():
            if stop.is_set():
                raise Stopped()
            left = deadline - _now()
            if left <= 0:
                return future.done()
            executor.spin_until_future_complete(future, timeout_sec=min(SPIN_PERIOD, left))
        return True


def _now() -> float:
    return time.monotonic()


class ReadyAnnouncer:
    """
    Publish a latched std_msgs/Empty once a node's subscriptions all see their publishers.

    The recorder's `recorder_ready` and the live node's `live_ready`: the planner waits
    for them (wait_for_recorder, wait_for_live), so a run starts only when they see
    every topic. A subscription that sees its publisher does not mean the publisher
    has matched it yet (discovery runs both ways): the announcement comes `ready_grace`
    s (READY_GRACE) after all matched, so the publishers' first messages are not missed.
    `optional` topics are not waited for (the live view's `map`, which may come from
    another stack); with `reset` the grace starts again when a publisher goes meanwhile.
    Checked every PERIOD s (it is on the run's start path); each topic's first match
    and the announcement are start-up trace marks. `on_ready` runs once, after it.
    """

    PERIOD = 0.02

    def __init__(self, node: Node, topic: str, subs: dict[str, Any], grace: float, *,
                 optional: tuple[str, ...] = (), reset: bool = False,
                 on_ready: Callable[[], None] | None = None) -> None:
        from std_msgs.msg import Empty

        self._empty = Empty
        self._pub = node.create_publisher(Empty, topic, QOS_LATCHED)
        self._subs, self._grace, self._reset = subs, grace, reset
        self._required = [name for name in subs if name not in optional]
        self._on_ready = on_ready
        self._matched_at: float | None = None
        self._seen: set[str] = set()
        self._timer = node.create_timer(self.PERIOD, self._check)

    @property
    def done(self) -> bool:
        """Tell whether the announcement has been published."""
        return self._timer.is_canceled()

    def _check(self) -> None:
        matched = {name: sub.get_publisher_count() > 0 for name, sub in self._subs.items()}
        for name, ok in matched.items():             # the start-up trace: when each came
            if ok and name not in self._seen:
                self._seen.add(name)
                mark(f'matched:{name}')
        if not all(matched[name] for name in self._required):
            if self._reset:
                self._matched_at = None
            return
        now = _now()
        if self._matched_at is None:
            self._matched_at = now
        if now - self._matched_at >= self._grace:
            self._pub.publish(self._empty())
            mark('ready')
            self._timer.cancel()
            if self._on_ready is not None:
                self._on_ready()


#: After a node's participant is destroyed its lock is held this much longer: the other
#: participants' receive threads have then handled its goodbye (see leaving_graph).
LEAVE_SETTLE = 0.05
#: The longest a node waits for another one to leave; then it leaves anyway (the holder hangs:
#: bringup's stop timeout ends it).
LEAVE_WAIT = 3.0


def leave_lock_file(domain_id: int) -> Path:
    """Return the lock file the nodes of ROS domain `domain_id` take to leave it one at a time."""
    return Path(tempfile.gettempdir()) / f'artplan-leave-domain-{int(domain_id)}.lock'


@contextmanager
def leaving_graph(domain_id: int, logger, settle: float = LEAVE_SETTLE,
                  wait: float = LEAVE_WAIT):
    """
    Hold the domain's leave lock (a file lock, across processes) while the body runs.

    Why: in Fast DDS 2.14 (the Jazzy wheels) rmw's destroy_participant calls
    DomainParticipant::set_listener(nullptr), which waits, holding the participant's
    listener mutex, for a running discovery callback to end; in these wheels (glibc 2.28,
    steady-clock wait converted with an overflow) that wait spins and the callback, which
    needs the mutex to end, never does: the node hangs in destroy_node for good. A
    discovery callback runs when another participant of the domain comes, goes or removes
    endpoints, i.e. when another node stops at the same moment (bringup, ros2 launch and a
    terminal's Ctrl-C signal every node at once). So the nodes of a domain leave it one at
    a time, whoever asks first; the lock is held `settle` s after the body so that the
    others have handled this node's goodbye before the next one destroys its participant.
    After `wait` s the node leaves anyway (the holder hangs), with a warning on `logger`
    (an rclpy logger; waiting at all is a debug line there). A lock file
    that cannot be opened (another user's, read-only /tmp) means no waiting.
    """
    fd = None
    try:
        fd = os.open(leave_lock_file(domain_id), os.O_RDONLY | os.O_CREAT, 0o666)
    except OSError:
        pass
    if fd is not None:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            logger.debug(f'waiting for another node of domain {domain_id} to leave the graph')
            deadline = _now() + wait
            while True:
                time.sleep(0.005)
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                    break
                except OSError:
                    if _now() >= deadline:
                        logger.warning(f'another node of domain {domain_id} did not leave '
                                       f'within {wait:.1f} s; leaving anyway')
                        break
    try:
        yield
        if fd is not None:
            time.sleep(settle)
    finally:
        if fd is not None:
            os.close(fd)              # releases the lock


def make_executor(context=None):
    """
    Return the executor every node spins: rclpy.experimental.EventsExecutor (public rclpy API).

    rclpy's SingleThreadedExecutor builds a new wait set from every entity of
    the node on each wake (a node has seven parameter services and two event
    handlers per topic: some 30 entities, 250-450 us a wake here), paid three
    times per lock-step step. The EventsExecutor (C++, in the Jazzy rclpy
    wheels used here, 7.1.6) is told by the middleware which entity has work and runs that
    callback, so a ring message is handled as soon as it arrives and nothing
    is rebuilt per message; callbacks still run one at a time in the spinning
    thread. bench/graph_speed.py measures it against both bare rings. An rclpy
    without it gets the SingleThreadedExecutor (same behaviour, slower).
    """
    try:
        from rclpy.experimental import EventsExecutor
    except ImportError:
        return SingleThreadedExecutor(context=context)
    return EventsExecutor(context=context)


def stop_on_signals() -> threading.Event:
    """
    SIGINT and SIGTERM set the returned event: the spin loop ends and the program exits 0.

    rclpy's own handlers are not installed (rclpy.init with SignalHandlerOptions.NO):
    they shut the context down at once, so the recorder could no longer drain
    what DDS still holds and a callback could be cut in the middle. A wait
    lasts at most SPIN_PERIOD, so the flag is seen within that. A signal that
    came while the program was still importing (nodes/_signals.py) counts too.
    `kill -USR1 <pid>` dumps every thread's stack (faulthandler).

    The node mains end with `gc.freeze()` after rclpy.try_shutdown: the
    interpreter's exit then skips the garbage collector's final passes over
    numba's and rclpy's object graphs (0.4-1.4 s here), so a node exits well
    within a second of the signal without leaving Python by os._exit.
    """
    stop = threading.Event()

    def on_signal(_signum, _frame):
        stop.set()

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, on_signal)
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    if _signals.PENDING:
        stop.set()
    return stop


#: the command-line option (before --ros-args) naming nodes to compose into a node's process
COMPOSE_OPTION = '--compose'
#: the nodes that can be composed into another node's process: name -> (module, class)
GUESTS = {'live': ('artplan_ros.nodes.live', 'LiveNode')}


def compose_guests(host: ArtNode, args: list[str] | None = None) -> None:
    """
    Construct the nodes `--compose NAME[,NAME]` names (ROS composition) into `host`'s process.

    They share its context (one DDS participant), its executor and its thread, and leave
    the graph with it: no process, interpreter, rclpy import or participant of their own
    (bringup --live composes the live view into the world this way). They are constructed
    with `host=`; their own `run` loop is not used. A StartupError of theirs
    propagates (the host's main reports it).
    """
    argv = list(sys.argv[1:] if args is None else args)
    if '--ros-args' in argv:
        argv = argv[:argv.index('--ros-args')]
    names = []
    for i, a in enumerate(argv):
        if a == COMPOSE_OPTION and i + 1 < len(argv):
            names += [n for n in argv[i + 1].split(',') if n]
        elif a.startswith(COMPOSE_OPTION + '='):
            names += [n for n in a.split('=', 1)[1].split(',') if n]
    for name in names:
        if name not in GUESTS:
            raise StartupError(f'{COMPOSE_OPTION} {name}: only {sorted(GUESTS)} can be composed')
        module, cls = GUESTS[name]
        started = time.thread_time()
        node_class = getattr(importlib.import_module(module), cls)
        imported = time.thread_time() - started
        guest = node_class(host.stop, host=host)
        guest.import_cpu = imported         # what the log's CPU share of the host counts too
        host.guests.append(guest)


def init_ros(args: list[str] | None = None) -> None:
    """rclpy.init without rclpy's signal handlers; bad --ros-args become a StartupError."""
    mark('imported')
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # noqa: BLE001 - rcl refuses bad --ros-args / params files
        raise StartupError(f'cannot start ROS: {str(exc).splitlines()[0]}') from None
    mark('rclpy-init')


def startup_failed(name: str, exc: Exception) -> int:
    """
    Print the one line of a start-up error, shut rclpy down, return exit code 2.

    A node whose constructor raised is already in the graph: the tracebacks of the error
    and of the errors it came from (`raise ... from None` keeps them as its context) hold
    it, and its DDS participant goes when it is collected. That happens here, inside the
    domain's leave lock (leaving_graph), like any other node's leaving: a recognizer
    refusing a damaged knowledge file once hung for good at exit, unlocked, beside other
    nodes.
    """
    print(f'[{name}] error: {exc}', file=sys.stderr, flush=True)
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:   # let go of the constructor's frames
        seen.add(id(exc))
        exc.__traceback__ = None
        exc = exc.__cause__ or exc.__context__
    try:
        domain_id = rclpy.get_default_context().get_domain_id()
    except Exception:  # noqa: BLE001 - rclpy never started: no participant to leave
        domain_id = None
    if domain_id is None:
        rclpy.try_shutdown()
        return 2
    with leaving_graph(domain_id, get_logger(name)):
        gc.collect()
        rclpy.try_shutdown()
    return 2
