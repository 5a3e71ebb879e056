# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
recorder: record every artplan topic into bags/<run-name>/ as a rosbag2 bag in MCAP storage.

ros2bag is not installable here, so the bag is written with the pure-Python
`rosbags` Writer (rosbag2 format version 9, storage 'mcap'). Messages are taken
as raw CDR bytes (no decode/encode), each topic's offered QoS is written in the
metadata (`offered_qos_profiles`; the latched topics as transient-local), and
the artplan_msgs types are registered in the rosbags typestore from the same
.msg text the interfaces were built from, so `ros2 bag play` on a ROS 2 Jazzy
install can play the bag. SIGINT / SIGTERM close the bag cleanly.

When every recorded topic has a matched publisher the recorder publishes a
latched `recorder_ready` (std_msgs/Empty, not recorded); the planner waits for
it (`wait_for_recorder`) so the bag holds the whole run.
"""

from __future__ import annotations

from artplan_ros.nodes._signals import install_early

if __name__ == '__main__':
    install_early()     # before the slow imports: a signal now still gives exit 0

import gc  # noqa: I100 (after install_early on purpose)
from pathlib import Path
import sys
import time

from artplan_ros.nodes.common import (ArtNode, init_ros, msg_class, Param, READY_GRACE,
                                      ReadyAnnouncer, SPIN_PERIOD, startup_failed, StartupError,
                                      stop_on_signals, TOPICS)
from artplan_ros.share import msg_share_dir
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

BAG_VERSION = 9          # the rosbag2 metadata version ROS 2 Jazzy writes
STORAGE = 'mcap'
#: rosbag2 writes an infinite duration this way (RMW_DURATION_INFINITE)
_INFINITE = (9223372036, 854775807)


def msg_dir() -> Path:
    """Return the artplan_msgs .msg folder: share/artplan_msgs/msg or the repo's msg_defs/."""
    found = msg_share_dir()
    if found is not None:
        return found
    raise FileNotFoundError('artplan_msgs .msg files not found (neither share/artplan_msgs/msg '
                            'in the ament index nor msg_defs/msg in the source tree)')


def make_typestore():
    """Return a rosbags typestore: Jazzy's standard types and artplan_msgs from their .msg."""
    from rosbags.typesys import get_types_from_msg, get_typestore, Stores

    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for f in sorted(msg_dir().glob('*.msg')):
        types.update(get_types_from_msg(f.read_text(), f'artplan_msgs/msg/{f.stem}'))
    store.register(types)
    return store


def message_definitions() -> dict[str, list[str]]:
    """
    Return {message type: [definition, RIHS01 hash]} of every recorded topic's type.

    What rosbags' Writer.add_connection takes from the typestore (make_typestore), kept
    per version of this package, of rosbags' type system and of the .msg files
    (code_cache): building the typestore (Jazzy's whole store, parsed .msg files) cost
    the recorder 0.1-0.2 s of CPU before it could spin, on the run's start path.
    """
    import rosbags.typesys

    from artplan_ros.code_cache import cached, key_of

    msgs = sorted(msg_dir().glob('*.msg'))
    inputs = '\n'.join([str(key_of(Path(rosbags.typesys.__file__).parent))]
                       + [f'{f.name}\n{f.read_text()}' for f in msgs])

    def compute() -> dict[str, list[str]]:
        store = make_typestore()
        return {t: [store.generate_msgdef(t, ros_version=2)[0], store.hash_rihs01(t)]
                for t in sorted({topic.type for topic in TOPICS})}
    return cached('recorder-msgdefs', compute, inputs)


def _not_yet(_data: bytes) -> None:
    """Stand in for a subscription's bag writer until the bag is open (no spin before)."""


def qos_to_rosbags(qos: QoSProfile):
    """Rclpy QoSProfile -> rosbags Qos (what the metadata's offered_qos_profiles holds)."""
    from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness, QosReliability,
                                    QosTime)

    inf = QosTime(*_INFINITE)
    return Qos(
        history=(
            QosHistory.KEEP_LAST if qos.history == HistoryPolicy.KEEP_LAST else QosHistory.KEEP_ALL
        ),
        depth=int(qos.depth),
        reliability=(
            QosReliability.RELIABLE
            if qos.reliability == ReliabilityPolicy.RELIABLE
            else QosReliability.BEST_EFFORT
        ),
        durability=(
            QosDurability.TRANSIENT_LOCAL
            if qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
            else QosDurability.VOLATILE
        ),
        deadline=inf,
        lifespan=inf,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=inf,
        avoid_ros_namespace_conventions=False,
    )


def qos_from_rosbags(q) -> QoSProfile:
    """Rosbags Qos (from a bag's metadata) -> rclpy QoSProfile for replay."""
    from rosbags.interfaces import QosDurability, QosHistory, QosReliability

    return QoSProfile(
        history=(
            HistoryPolicy.KEEP_ALL if q.history == QosHistory.KEEP_ALL else HistoryPolicy.KEEP_LAST
        ),
        depth=max(1, int(q.depth or 1)),
        reliability=(
            ReliabilityPolicy.BEST_EFFORT
            if q.reliability == QosReliability.BEST_EFFORT
            else ReliabilityPolicy.RELIABLE
        ),
        durability=(
            DurabilityPolicy.TRANSIENT_LOCAL
            if q.durability == QosDurability.TRANSIENT_LOCAL
            else DurabilityPolicy.VOLATILE
        ),
    )


class RecorderNode(ArtNode):
    """Subscribes (raw) to every artplan topic and writes the CDR bytes to an MCAP bag."""

    PARAMS = [
        Param('bag_dir', 'bags', 'folder the bags are written under (bags/<run-name>/)'),
        Param('run_name', '', 'bag folder name; empty = run-YYYYmmdd-HHMMSS'),
        READY_GRACE,
    ]

    def __init__(self, stop, **kw) -> None:
        super().__init__('recorder', stop, **kw)
        name = self.p['run_name'] or time.strftime('run-%Y%m%d-%H%M%S')
        if '/' in name or name in ('.', '..'):
            raise StartupError(f"run_name '{name}' must be a plain folder name")
        self.path = Path(self.p['bag_dir']) / name
        if self.path.exists():
            raise StartupError(f'bag folder {self.path} exists already; choose another run_name')
        # the entities first, so their discovery (the planner waits for recorder_ready, which
        # waits for every topic's publisher) overlaps rosbags' import, the typestore and the
        # bag's opening; each subscription gets its bag writer below, before the node spins
        self.writer = None
        self.counts: dict[str, int] = {}
        self._subs = [self.create_subscription(msg_class(t.type), t.name, _not_yet, t.qos,
                                               raw=True) for t in TOPICS]
        # recorder_ready's publisher too (the planner's last match); it announces only
        # from the spin on, when the bag below is open
        self._ready = ReadyAnnouncer(
            self, 'recorder_ready', {t.name: sub for t, sub in zip(TOPICS, self._subs)},
            self.p['ready_grace'],
            on_ready=lambda: self.get_logger().info('all topics matched; recorder ready'))
        from rosbags.rosbag2 import StoragePlugin, Writer

        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            defs = message_definitions()
        except (OSError, FileNotFoundError) as exc:
            raise StartupError(f'cannot prepare the bag: {exc}') from None
        self.writer = Writer(self.path, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        for t, sub in zip(TOPICS, self._subs):
            sub.callback = self._writer_for(t, *defs[t.type])
        self.get_logger().info(f'recording {len(TOPICS)} topics into {self.path}')

    def _writer_for(self, topic, msgdef: str, rihs01: str):
        sub_name = self.resolve_topic_name(topic.name)
        conn = self.writer.add_connection(
            sub_name, topic.type, msgdef=msgdef, rihs01=rihs01, serialization_format='cdr',
            offered_qos_profiles=[qos_to_rosbags(topic.qos)])
        write = self.writer.write
        clock = time.time_ns
        counts = self.counts
        counts[sub_name] = 0

        def on_msg(data: bytes) -> None:
            write(conn, clock(), data)
            counts[sub_name] += 1
        return on_msg

    def run(self, executor) -> None:
        """
        Spin until stopped, then drain what DDS still holds (bounded) before closing.

        Every subscription is raw, so the CDR bytes go straight to the writer.
        """
        super().run(executor)
        quiet_since, last = time.monotonic(), -1
        end = time.monotonic() + 2.0
        while time.monotonic() < end and time.monotonic() - quiet_since < 0.3:
            executor.spin_once(timeout_sec=SPIN_PERIOD)
            total = sum(self.counts.values())
            if total != last:
                quiet_since, last = time.monotonic(), total

    def on_shutdown(self) -> None:
        """Close the bag: writes the MCAP summary and metadata.yaml."""
        if self.writer is not None:
            self.writer.close()
            self.writer = None
            total = sum(self.counts.values())
            self.get_logger().info(f'bag closed: {self.path} ({total} messages)')


def main(args: list[str] | None = None) -> int:
    """`ros2 run artplan_ros recorder`: exit 0 on Ctrl-C/SIGTERM, 2 (one line) on a bad start."""
    stop = stop_on_signals()
    try:
        init_ros(args)
        node = RecorderNode(stop)
    except StartupError as exc:
        return startup_failed('recorder', exc)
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
