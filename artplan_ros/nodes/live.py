# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
live: the running graph served to Foxglove over the Foxglove WebSocket protocol (foxglove-sdk).

It subscribes (raw CDR, no decoding) to the topics a viewer wants (map, goal,
pose, path, structure_view, sensor_flags, action_plan, episode_event and
episode_result, which carries k and N per episode) and logs each message on a
Foxglove channel of the same name with the ROS 2 schema (`ros2msg`, the
definition text rosbag2 writes, generated ahead in live_schemas.py so start-up
needs no rosbags) and `cdr` encoding, so Foxglove decodes them as it decodes a
bag. Its subscriptions hold up to LIVE_DEPTH messages, and once ready it
forwards in batches (`live_batch`), so a niced viewer that lags the ring loses
nothing and wakes a few times a second, not once per message. The server listens
on `live_host:live_port` (localhost by default). A client that subscribes later
gets the last message of each latched topic (map, goal, structure view, plan,
event) at once, as a late ROS subscriber would. Once every served topic but
`map` (which may come from another stack) has had a publisher for `ready_grace`
seconds, it publishes the latched `live_ready` (std_msgs/Empty); bringup --live
makes the planner wait for it (`wait_for_live`), so a short run is not over
before the view has seen it. The node starts at full speed and lowers the
priority of every thread of it (`live_nice`) once ready.

Composed into another node's process (common.compose_guests; bringup --live
puts it into the world's: `world --compose live`) it shares that node's
executor, thread and DDS participant: no process, interpreter or participant
of its own and one leave of the graph less at the stop. The host's own step
topic (the world's pose, its TAPPED) is handed over in the process and
serialized here, not published over DDS; the step topics of other nodes are
read best-effort (a third of a reliable reader's cost to their publisher; the
host is not niced, so it keeps up); callbacks only hold the bytes, a timer
forwards them every `live_batch` s in one burst, and only the WebSocket
server's threads are niced. No TF is published
(there is no tf2_msgs wheel): poses are PoseStamped in frame `map`, which
Foxglove's 3D panel shows in that frame.
"""

from __future__ import annotations

from artplan_ros.nodes._signals import install_early

if __name__ == '__main__':
    install_early()     # before the slow imports: a signal now still gives exit 0

import copy  # noqa: I100 (after install_early on purpose)
import gc
import os
from pathlib import Path
import sys
import time

from artplan_ros.nodes.common import (ArtNode, init_ros, msg_class, Param, QOS_LATCHED,
                                      QOS_STEP, READY_GRACE, ReadyAnnouncer, SPIN_PERIOD,
                                      startup_failed, StartupError, stop_on_signals,
                                      TOPIC_BY_NAME)
from artplan_ros.share import msg_share_dir
import foxglove
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import ReliabilityPolicy
from rclpy.serialization import serialize_message
from rclpy.task import Future

#: the topics served, in the order a viewer's panels use them
LIVE_TOPICS = ('map', 'goal', 'pose', 'path', 'structure_view', 'sensor_flags', 'action_plan',
               'episode_event', 'episode_result')
#: history the live node's subscriptions keep (at least): it runs niced (live_nice), so on a
#: loaded machine its callbacks may fall behind the ring; a topic's own depth (10 per step)
#: would then let DDS drop the oldest unforwarded messages
LIVE_DEPTH = 1000
#: messages the Foxglove server queues per client (its message_backlog_size; the SDK's default
#: 1024 drops the oldest beyond that): once niced (live_nice), the server's threads may lag a
#: loaded machine's ring by a second or more (2000 step messages a second), which it then sends
MAX_BACKLOG = 8192
#: seconds of one spin round in batch mode (live_batch), and the messages forwarded in one
#: round below which the node has caught up and may sleep (a round of a backlog forwards more)
BATCH_ROUND = 0.002
BATCH_BUSY = 8


def schema_texts(type_names) -> dict[str, str]:
    """
    Return the ROS 2 definition text (`ros2msg`, as rosbag2 writes it) of each message type.

    rosbags generates them from a typestore that holds just these types and the ones
    they use, parsed from the installed .msg files (share/<package>/msg/): loading
    rosbags' whole Jazzy store cost 0.2-0.5 s of the live node's start-up here.
    """
    from ament_index_python.packages import get_package_share_directory
    from rosbags.typesys import get_types_from_msg, get_typestore, Stores

    store = get_typestore(Stores.EMPTY)
    todo = list(type_names)
    while todo:
        name = todo.pop()
        if name in store.fielddefs:
            continue
        pkg, _, short = name.split('/')
        folder = (msg_share_dir() if pkg == 'artplan_msgs'
                  else Path(get_package_share_directory(pkg)) / 'msg')
        types = get_types_from_msg((folder / f'{short}.msg').read_text(encoding='utf-8'), name)
        store.register(types)
        todo += [t for t in _type_refs(types[name][1]) if t not in store.fielddefs]
    return {n: store.generate_msgdef(n, ros_version=2)[0] for n in type_names}


def channel_schemas(type_names) -> dict[str, str]:
    """
    Return the definition texts of `type_names`: the generated live_schemas, else schema_texts.

    live_schemas.py holds them ready (no rosbags import at start-up); it is used
    only while the installed artplan_msgs .msg files are those it was generated
    from (a fingerprint of their text), so a changed message never gets a stale schema.
    """
    from artplan_ros.nodes import live_schemas

    if (live_schemas.ARTPLAN_MSGS == artplan_msgs_fingerprint()
            and all(t in live_schemas.SCHEMAS for t in type_names)):
        return {t: live_schemas.SCHEMAS[t] for t in type_names}
    return schema_texts(type_names)


def artplan_msgs_fingerprint() -> str:
    """Return the sha256 of the installed artplan_msgs .msg files (names and texts)."""
    import hashlib

    h = hashlib.sha256()
    for f in sorted(msg_share_dir().glob('*.msg')):
        h.update(f.name.encode() + b'\0' + f.read_bytes() + b'\0')
    return h.hexdigest()


def render_schemas() -> str:
    """Return the text of live_schemas.py (the served topics' definitions, generated)."""
    types = sorted({TOPIC_BY_NAME[n].type for n in LIVE_TOPICS})
    texts = schema_texts(types)
    out = ['# Copyright 2026 artplan_ros maintainers',
           '# SPDX-License-Identifier: Apache-2.0',
           '',
           '"""',
           "The live node's channel schemas (ros2msg texts, from rosbags): a generated file.",
           '',
           'Regenerate it after a message change (test/nodes/test_live.py checks it), writing',
           'the output of::',
           '',
           '    python -c "from artplan_ros.nodes.live import render_schemas as r; '
           'print(r(), end=\'\')"',
           '',
           'to artplan_ros/nodes/live_schemas.py.',
           '"""',
           '',
           '#: sha256 of the artplan_msgs .msg files these texts were generated from',
           f'ARTPLAN_MSGS = {artplan_msgs_fingerprint()!r}',
           '',
           'SCHEMAS = {']
    for t in types:
        out.append(f'    {t!r}: (')
        out += [f'        {line!r}' for line in texts[t].splitlines(keepends=True)]
        out.append('    ),')
    out.append('}')
    return '\n'.join(out) + '\n'


def thread_ids() -> set[int]:
    """Return the ids of this process's threads (/proc/self/task; empty where there is none)."""
    try:
        return {int(t) for t in os.listdir('/proc/self/task')}
    except OSError:
        return set()


def thread_name(tid: int) -> str:
    """Return the name of thread `tid` of this process ('' if it has ended)."""
    try:
        return Path(f'/proc/self/task/{tid}/comm').read_text().strip()
    except OSError:
        return ''


def nice_all_threads(increment: int, tids: set[int] | None = None) -> None:
    """
    Add `increment` to the niceness of every thread of this process (at most 19), or of `tids`.

    On Linux the nice value belongs to a thread: os.nice changes the calling
    thread's only, and the DDS threads (which take every message off the
    transport) and the WebSocket server's were started before. Each thread is
    reniced by its id (/proc/self/task); threads started later inherit it. Where
    there is no /proc, os.nice (per process there; not with `tids`).
    """
    if tids is None:
        tids = thread_ids()
        if not tids:
            os.nice(increment)
            return
    for tid in tids:
        try:
            now = os.getpriority(os.PRIO_PROCESS, tid)
            os.setpriority(os.PRIO_PROCESS, tid, min(19, now + increment))
        except OSError:             # the thread has ended meanwhile
            pass


def _type_refs(fields):
    """Yield the 'pkg/msg/Type' names a rosbags field list refers to (nested in its tuples)."""
    if isinstance(fields, str):
        if fields.count('/') == 2:
            yield fields
    elif isinstance(fields, (tuple, list)):
        for item in fields:
            yield from _type_refs(item)


class LiveNode(ArtNode):
    """Forwards the graph's topics, raw CDR, to a Foxglove WebSocket server."""

    PARAMS = [
        Param(
            'live_host',
            '127.0.0.1',
            'address the Foxglove WebSocket server listens on ' '(localhost)',
        ),
        Param(
            'live_port',
            8765,
            'port of the Foxglove WebSocket server (ws://localhost:PORT)',
            1,
            65535,
        ),
        READY_GRACE,        # the recorder's parameter (same name and meaning)
        Param(
            'live_batch',
            0.05,
            'seconds the node, once ready and caught up, lets messages gather before '
            'forwarding them in one go (fewer wake-ups: less CPU taken from the ring; '
            'the view lags by up to this); 0 = forward each message as it comes (composed '
            "into another node's process: every 2 ms)",
            0.0,
            1.0,
            live=True,
        ),
        Param(
            'live_nice',
            10,
            'CPU niceness added to every thread of this process (DDS and WebSocket '
            'ones too) once it is ready (it starts at '
            'full speed: the run waits for it): a viewer yields the CPU to the '
            'lock-step ring on a loaded machine (0 = as the other nodes); composed into '
            "another node's process: only the WebSocket server's threads, from the start",
            0,
            19,
        ),
    ]

    def __init__(self, stop, host: ArtNode | None = None, **kw) -> None:
        started = time.thread_time()
        super().__init__('live', stop, **kw)
        #: in another node's process (common.compose_guests): its executor, no renicing;
        #: the host's own topics it hands over (TAPPED) are taken from it, not over DDS
        self.composed = host is not None
        composed = self.composed
        tapped = host.TAPPED if host is not None else ()
        texts = channel_schemas(sorted({TOPIC_BY_NAME[n].type for n in LIVE_TOPICS}))
        self.last: dict[int, bytes] = {}            # channel id -> last message of a latched topic
        self.channels = {}
        self.counts: dict[str, int] = {}
        self._forwarded = [0]                       # messages forwarded (batch mode counts)
        #: composed: the CPU seconds of the host's thread spent on the live view (construction,
        #: callbacks, flushes; compose_guests adds its import to `import_cpu`), what the log's
        #: 'CPU' reports then
        self._cpu = [0.0]
        self.import_cpu = 0.0
        #: composed: (channel, data, log time) held by the callbacks until the flush timer
        self._pending: list = []
        self._subs = {}
        listener = _Listener(self)
        before = thread_ids()
        try:
            self.server = foxglove.start_server(name='artplan', host=self.p['live_host'],
                                                port=self.p['live_port'], server_listener=listener,
                                                message_backlog_size=MAX_BACKLOG)
        except Exception as exc:  # noqa: BLE001 - e.g. the port is taken
            raise StartupError(f"cannot start the Foxglove server on {self.p['live_host']}:"
                               f"{self.p['live_port']}: {exc}") from None
        #: the WebSocket server's threads (started just now; not a DDS thread that a discovery
        #: event may have started meanwhile): composed, only these are niced
        self.server_threads = {t for t in thread_ids() - before
                               if not thread_name(t).startswith('dds.')}
        if composed and self.p['live_nice']:
            nice_all_threads(self.p['live_nice'], self.server_threads)
        for name in LIVE_TOPICS:
            topic = TOPIC_BY_NAME[name]
            full = self.resolve_topic_name(name)
            ch = foxglove.Channel(full, schema=foxglove.Schema(name=topic.type, encoding='ros2msg',
                                                               data=texts[topic.type].encode()),
                                  message_encoding='cdr')
            self.channels[ch.id()] = ch
            latched = topic.qos.durability == QOS_LATCHED.durability
            forward = self._forward(ch, latched, full)
            if name in tapped:              # the host's message itself, serialized here
                host.taps.setdefault(name, []).append(self._tap(forward))
                continue
            qos = copy.copy(topic.qos)      # same QoS, deeper history (LIVE_DEPTH)
            qos.depth = max(qos.depth, LIVE_DEPTH)
            if composed and topic.qos == QOS_STEP:
                # a best-effort reader costs the lock-step publisher (vision) a third of a
                # reliable one; the host is not niced, so it keeps up with the ring
                qos.reliability = ReliabilityPolicy.BEST_EFFORT
            self._subs[name] = self.create_subscription(
                msg_class(topic.type), name, forward, qos, raw=True)
        # `map` may come from another stack (map_source:=topic): not waited for
        self._ready = ReadyAnnouncer(self, 'live_ready', self._subs,
                                     self.p['ready_grace'], optional=('map',), reset=True,
                                     on_ready=self._on_ready)
        self._flush_timer = None
        if composed:        # the host's executor: no sleeping loop, a timer forwards in bursts
            self._flush_timer = self.create_timer(max(self.p['live_batch'], BATCH_ROUND),
                                                  self._flush)
            self._cpu[0] += time.thread_time() - started
        self.get_logger().info(f"Foxglove WebSocket server on ws://{self.p['live_host']}:"
                               f"{self.p['live_port']} ({len(self.channels)} channels)")

    def on_live_param(self, name: str, value) -> None:
        """Composed: a new `live_batch` is the flush timer's new period (0: every round)."""
        if name == 'live_batch' and self._flush_timer is not None:
            self.destroy_timer(self._flush_timer)
            self._flush_timer = self.create_timer(max(float(value), BATCH_ROUND), self._flush)

    def _on_ready(self) -> None:
        """Once live_ready is out: log it and lower the priority (it started at full speed)."""
        self.get_logger().info('every served topic has a publisher; live ready (CPU '
                               f'{self.cpu_seconds():.2f} s)')
        if self.p['live_nice'] and not self.composed:
            nice_all_threads(self.p['live_nice'])

    def run(self, executor) -> None:
        """
        Spin until stopped, many callbacks per call; once ready, forward in batches.

        spin_until_future_complete on a future that never completes keeps the
        executor's loop in C++ for up to SPIN_PERIOD, not one Python round per
        forwarded message; the stop flag is checked between calls. Once ready,
        with `live_batch` > 0, the node sleeps `live_batch` s whenever it has caught
        up (fewer than BATCH_BUSY messages in a BATCH_ROUND) and then forwards
        what gathered in one go: a few wake-ups a second instead of one per
        message (a third of the CPU per message here), the view up to
        `live_batch` late. Behind (a full round) or under a stream faster than
        BATCH_BUSY a round, it does not sleep: it never falls behind for it, and
        what waits meanwhile is held by the subscriptions' LIVE_DEPTH.
        """
        never = Future()
        stop, forwarded = self.stop, self._forwarded
        while not stop.is_set() and not self.done:
            batch = self.p['live_batch'] if self._ready.done else 0.0
            if not batch:
                executor.spin_until_future_complete(never, timeout_sec=SPIN_PERIOD)
                continue
            before = forwarded[0]
            executor.spin_until_future_complete(never, timeout_sec=BATCH_ROUND)
            if forwarded[0] - before < BATCH_BUSY:
                time.sleep(batch)       # caught up: let the next batch gather

    def _forward(self, ch, latched: bool, name: str):
        cid = ch.id()
        last = self.last
        counts = self.counts
        counts[name] = 0
        forwarded = self._forwarded
        pending = self._pending
        cpu = self._cpu
        clock = time.thread_time

        def on_msg(data: bytes) -> None:
            if latched:
                last[cid] = data
            ch.log(data, log_time=time.time_ns())
            counts[name] += 1
            forwarded[0] += 1

        def held(data: bytes) -> None:      # composed: held until the flush timer
            t = clock()
            if latched:
                last[cid] = data
            pending.append((ch, data, time.time_ns()))
            counts[name] += 1
            forwarded[0] += 1
            cpu[0] += clock() - t
        return held if self.composed else on_msg

    def _tap(self, forward):
        """Return a host tap: serialize the host's message (CDR, as DDS would) and forward it."""
        cpu, clock = self._cpu, time.thread_time

        def tap(msg) -> None:
            t = clock()
            data = serialize_message(msg)
            cpu[0] += clock() - t
            forward(data)
        return tap

    def _flush(self) -> None:
        """Composed: log what the callbacks held since the last flush, in one burst."""
        pending = self._pending
        if pending:
            t = time.thread_time()
            batch = pending[:]
            del pending[:len(batch)]
            for ch, data, stamp in batch:
                ch.log(data, log_time=stamp)
            self._cpu[0] += time.thread_time() - t

    def cpu_seconds(self) -> float:
        """Return the CPU seconds of the live view: its process's, or (composed) its share."""
        return self._cpu[0] + self.import_cpu if self.composed else time.process_time()

    def resend_latched(self, channel_id: int) -> None:
        """Give a client that subscribed the current value of a latched topic."""
        data = self.last.get(channel_id)
        ch = self.channels.get(channel_id)
        if data is not None and ch is not None:
            ch.log(data, log_time=time.time_ns())

    def on_shutdown(self) -> None:
        self._flush()
        self.server.stop()
        self.get_logger().info('forwarded ' + ', '.join(f'{k} {v}' for k, v in self.counts.items())
                               + f'; CPU {self.cpu_seconds():.2f} s'
                               + (" (in the host's thread)" if self.composed else ''))


class _Listener(foxglove.ServerListener):
    """foxglove ServerListener: re-send latched values to a new subscriber."""

    def __init__(self, node: LiveNode) -> None:
        self.node = node

    def on_subscribe(self, client, channel) -> None:
        self.node.resend_latched(channel.id)


def main(args: list[str] | None = None) -> int:
    """`ros2 run artplan_ros live`: exit 0 on Ctrl-C/SIGTERM, 2 (one line) on a bad start."""
    stop = stop_on_signals()
    try:
        init_ros(args)
        node = LiveNode(stop)
    except StartupError as exc:
        return startup_failed('live', exc)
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
