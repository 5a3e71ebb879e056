"""Shared plumbing for the artplan nodes: QoS, topic table, parameters, signals, spinning.

Every node program is a thin adapter around a core object. This module keeps
what they share in one place so the nodes stay short:

- the topic table (`TOPICS`): name, message type and offered QoS of every topic
  the graph publishes; the recorder records exactly these, the README documents them;
- `Param` / `declare_params`: every tunable is a declared ROS parameter with a
  description and a range; an out-of-range value at start-up becomes a
  `StartupError` (exit code 2), at run time a rejected SetParameters result;
- `run_node`: rclpy start-up without rclpy's own signal handlers, so SIGINT and
  SIGTERM both end the spin loop and the process exits 0;
- `guarded`: callbacks never crash a node on bad input; they log what was wrong.
"""

from __future__ import annotations

import faulthandler
import functools
import math
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass
from typing import Any, Callable

import rclpy
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterException,
)
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from artplan_ros.nodes import _signals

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
    type: str          # e.g. "nav_msgs/msg/OccupancyGrid"
    qos: QoSProfile
    publisher: str
    meaning: str


#: Every topic the graph publishes (relative names; a namespace moves them all).
TOPICS: tuple[Topic, ...] = (
    Topic("map", "nav_msgs/msg/OccupancyGrid", QOS_LATCHED, "world",
          "the n x m binary work space of the current scenario (sec. 3.2), 100 = obstacle"),
    Topic("goal", "geometry_msgs/msg/PoseStamped", QOS_LATCHED, "world",
          "the goal state g"),
    Topic("pose", "geometry_msgs/msg/PoseStamped", QOS_STEP, "world",
          "the robot state s(t) after each move"),
    Topic("episode_event", "artplan_msgs/msg/EpisodeEvent", QOS_EVENTS, "world",
          "start / end of an episode (one scenario)"),
    Topic("move_result", "artplan_msgs/msg/MoveResult", QOS_STEP, "world",
          "the new state s(t+1) after action a; collision = the move stopped at contact"),
    Topic("sensor_flags", "artplan_msgs/msg/SensorFlags", QOS_STEP, "vision",
          "the two sensor loops' obstacle flags at s(t+1)"),
    Topic("structure_view", "nav_msgs/msg/OccupancyGrid", QOS_LATCHED, "vision",
          "the robot-relative binary structure matrix, the ART input vector"),
    Topic("move", "artplan_msgs/msg/Move", QOS_STEP, "planner",
          "action a in A(s): lm(d), rm(d), fm(d) or bm(d)"),
    Topic("action_plan", "artplan_msgs/msg/ActionPlan", QOS_LATCHED, "planner",
          "the active action plan Pl of the recognised class (empty: no plan, search)"),
    Topic("path", "nav_msgs/msg/Path", QOS_REPORT, "planner",
          "the executed path of the episode"),
    Topic("episode_result", "artplan_msgs/msg/EpisodeResult", QOS_REPORT, "planner",
          "one episode's outcome: path length, reward U, class, knowledge level k, N"),
    Topic("recognition", "artplan_msgs/msg/Recognition", QOS_REPORT, "recognizer",
          "the ART network's answer: class theta, choice T, new class, N"),
)

TOPIC_BY_NAME = {t.name: t for t in TOPICS}

#: Services: name -> (type, server, client, meaning).
SERVICES = {
    "start_episode": ("artplan_msgs/srv/StartEpisode", "world", "planner",
                      "load scenario i and start an episode"),
    "classify": ("artplan_msgs/srv/Classify", "recognizer", "planner",
                 "recognise the structure view (ART, working mode keeps learning); returns the class's plan"),
    "commit_episode": ("artplan_msgs/srv/CommitEpisode", "recognizer", "planner",
                       "offer the episode's plan to the plan library and update k (with classify's ticket)"),
    "resume": ("artplan_msgs/srv/Resume", "recognizer", "planner",
               "the episodes a (re)started planner's run has committed and its random state"),
}


# ---------------------------------------------------------------------------
# Parameters


class StartupError(Exception):
    """A node cannot start (bad parameter, unreadable file): exit code 2, no traceback."""


class BadInput(ValueError):
    """A message or request that a callback refuses; logged, the node keeps serving."""


@dataclass(frozen=True)
class Param:
    """A declared parameter: default (its type fixes the parameter type), description, range.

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
            rng = f" [{self.lo}, {self.hi}]"
            d.additional_constraints = "integer in" + rng
        elif isinstance(self.default, float):
            d.type = ParameterType.PARAMETER_DOUBLE
            if self.lo is not None or self.hi is not None:
                d.floating_point_range = [FloatingPointRange(
                    from_value=float(self.lo if self.lo is not None else -1e300),
                    to_value=float(self.hi if self.hi is not None else 1e300), step=0.0)]
            d.additional_constraints = f"floating point in [{self.lo}, {self.hi}]"
        elif isinstance(self.default, str):
            d.type = ParameterType.PARAMETER_STRING
        else:
            raise TypeError(f"unsupported parameter default for {self.name}: {self.default!r}")
        return d


_TYPE_WORDS = {bool: "a boolean (true/false)", int: "an integer", float: "a floating point number (write 1.0, not 1)",
               str: "a string"}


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
                f"parameter '{spec.name}' must be {_TYPE_WORDS[type(spec.default)]}: {exc}") from None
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
                           "restart the node (or pass it in the params file) to change it")
            if isinstance(p.value, float) and not math.isfinite(p.value):
                return SetParametersResult(successful=False, reason=f"parameter '{p.name}' must be finite")
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)
    return values


def _reason(exc: Exception) -> str:
    text = str(exc)
    return text.split("Reason: ", 1)[1] if "Reason: " in text else text


def check(cond: bool, message: str) -> None:
    """Raise StartupError(message) unless `cond` (start-up validation beyond ranges)."""
    if not cond:
        raise StartupError(message)


# ---------------------------------------------------------------------------
# Callbacks, stopping, spinning


#: The one timeout every spin_once call uses. rclpy's executor keeps its
#: ready-callback generator only while spin_once is called with the same
#: arguments; a changing timeout rebuilt the wait set on every call and cost a
#: fresh wait per message, so deadlines are checked here instead.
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
                self.get_logger().error(f"rejected {what}: {exc}")
            except Exception as exc:  # noqa: BLE001 - a node must keep serving
                self.get_logger().error(f"error while handling {what}: {type(exc).__name__}: {exc}")
            return None
        return wrapper
    return deco


class ArtNode(Node):
    """Base of the artplan nodes: declared parameters, stop flag, an efficient spin loop."""

    #: set by the subclass: the node's parameters
    PARAMS: list[Param] = []

    def __init__(self, name: str, stop: threading.Event, **kwargs) -> None:
        super().__init__(name, **kwargs)
        self.stop = stop
        self.done = False          # set to end the spin loop normally
        self.exit_code = 0
        self.p = declare_params(self, self.PARAMS)
        self.add_post_set_parameters_callback(self._post_set)

    def _post_set(self, params) -> None:
        for prm in params:
            if prm.name in self.p:
                self.p[prm.name] = prm.value
                self.on_live_param(prm.name, prm.value)

    def on_live_param(self, name: str, value: Any) -> None:
        """Hook: a live parameter changed at run time."""

    def on_shutdown(self) -> None:
        """Hook: called once after the spin loop ended (close files, save state)."""

    def run(self, executor: SingleThreadedExecutor) -> None:
        """Spin until stopped; subclasses with a driver loop override this."""
        while not self.stop.is_set() and not self.done:
            executor.spin_once(timeout_sec=SPIN_PERIOD)

    def spin_until(self, executor: SingleThreadedExecutor, predicate: Callable[[], bool],
                   timeout: float) -> bool:
        """Spin until `predicate()` is true (True) or `timeout` seconds pass (False).

        Raises Stopped when a signal asked the node to stop, so no wait outlives Ctrl-C.
        """
        if predicate():
            return True
        deadline = _now() + timeout
        hot = getattr(self, "hot_loop", None)
        if hot is not None:
            def spin(timeout_sec):
                hot.wait(min(timeout_sec, max(deadline - _now(), 0.0)))
        else:
            spin = executor.spin_once
        stop = self.stop
        while True:
            if stop.is_set():
                raise Stopped()
            if _now() >= deadline:
                return predicate()
            spin(timeout_sec=SPIN_PERIOD)
            if predicate():
                return True


def _now() -> float:
    return time.monotonic()


class HotLoop:
    """A lean wait loop for the lock-step ring: one rcl wait per message on the hot path.

    rclpy's SingleThreadedExecutor.spin_once costs several hundred microseconds
    of Python per callback (it rebuilds the wait set through context managers,
    wraps every callback in a Task, and so on), paid three times per step. This
    loop waits on one wait set that holds every subscription, service, client
    and timer of the node; a message on a `hot` subscription (the ring topic the
    node answers) is taken and handed to its callback directly, anything else
    ready (services, latched topics, client answers, timers) is left to the
    executor (`spin_once(timeout_sec=0)`), so every other behaviour is rclpy's own.
    """

    def __init__(self, node: Node, executor: SingleThreadedExecutor, hot: list) -> None:
        self.node, self.executor = node, executor
        self.hot = list(hot)
        self._hot_ptrs = {sub.handle.pointer for sub in self.hot}
        self._ws = None
        self._sizes = None

    def _wait_set(self, subs, clis, srvs, tmrs):
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
        sizes = (len(subs), len(clis), len(srvs), len(tmrs))
        if self._ws is None or sizes != self._sizes:
            self._ws = _rclpy.WaitSet(sizes[0], 0, sizes[3], sizes[1], sizes[2], 0,
                                      self.node.context.handle)
            self._sizes = sizes
        return self._ws

    def wait(self, timeout_sec: float) -> bool:
        """Wait once, at most `timeout_sec`; True when a hot message was handled."""
        node = self.node
        subs, clis, srvs, tmrs = (list(node.subscriptions), list(node.clients),
                                  list(node.services), list(node.timers))
        ws = self._wait_set(subs, clis, srvs, tmrs)
        ws.clear_entities()
        for e in subs:
            ws.add_subscription(e.handle)
        for e in clis:
            ws.add_client(e.handle)
        for e in srvs:
            ws.add_service(e.handle)
        for e in tmrs:
            ws.add_timer(e.handle)
        ws.wait(int(timeout_sec * 1e9))
        ready = ws.get_ready_entities("subscription")
        handled = False
        cold = bool(ws.get_ready_entities("service") or ws.get_ready_entities("client")
                    or ws.get_ready_entities("timer"))
        for sub in self.hot:
            if sub.handle.pointer in ready:
                taken = sub.handle.take_message(sub.msg_type, sub.raw)
                if taken is not None:
                    sub.callback(taken[0])
                    handled = True
        if not cold:
            hot_ptrs = self._hot_ptrs
            cold = any(p not in hot_ptrs for p in ready)
        if cold or not (ready or handled):     # idle timeout: let rclpy see its waitables too
            self.executor.spin_once(timeout_sec=0)
        return handled

    def spin(self, node: "ArtNode") -> None:
        """ArtNode.run with this loop: until stopped or done."""
        stop = node.stop
        while not stop.is_set() and not node.done:
            self.wait(SPIN_PERIOD)


def run_node(factory: Callable[[threading.Event], ArtNode], argv: list[str] | None = None,
             name: str = "artplan", fast_exit: bool = True) -> int:
    """Run the node program and end the process with its exit code (see _run_node).

    With `fast_exit` the process ends right after the clean shutdown (atexit
    hooks run, files are closed) without the interpreter's slow teardown of
    numba/LLVM and the DDS libraries, which took seconds and could outlast a
    supervisor's stop timeout.
    """
    code = _run_node(factory, argv, name)
    if fast_exit:
        import atexit
        try:
            atexit._run_exitfuncs()
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)
    return code


def _run_node(factory: Callable[[threading.Event], ArtNode], argv: list[str] | None,
              name: str) -> int:
    """Start rclpy, build the node, spin it, stop cleanly; returns the process exit code.

    SIGINT and SIGTERM set a stop flag (rclpy's own handlers are disabled, so
    Ctrl-C does not raise inside a callback) and the process exits 0. A
    StartupError is printed as one clear line and gives exit code 2.
    """
    argv = list(sys.argv if argv is None else argv)
    stop = threading.Event()

    def on_signal(signum, _frame):
        stop.set()

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    faulthandler.register(signal.SIGUSR1, all_threads=True)   # `kill -USR1 <pid>`: dump stacks
    if _signals.PENDING:                # a signal arrived while the program was importing
        return 0
    context = rclpy.Context()
    node = None
    code = 0
    try:
        try:
            rclpy.init(args=argv, context=context, signal_handler_options=SignalHandlerOptions.NO)
        except Exception as exc:  # noqa: BLE001 - rcl refuses bad --ros-args / params files
            print(f"[{name}] error: cannot start ROS: {str(exc).splitlines()[0]}", file=sys.stderr, flush=True)
            return 2
        try:
            node = factory(stop, context=context)
        except StartupError as exc:
            print(f"[{name}] error: {exc}", file=sys.stderr, flush=True)
            return 2
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        try:
            node.run(executor)
        except Stopped:
            pass
        finally:
            node.on_shutdown()
        code = node.exit_code
        executor.shutdown(timeout_sec=1.0)
    except StartupError as exc:
        print(f"[{name}] error: {exc}", file=sys.stderr, flush=True)
        code = 2
    finally:
        if node is not None:
            try:
                node.destroy_node()
            except Exception:  # noqa: BLE001 - shutting down anyway
                pass
        try:
            context.try_shutdown()
        except Exception:  # noqa: BLE001
            pass
        for s, h in old.items():
            signal.signal(s, h)
    return code
