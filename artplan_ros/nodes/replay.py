# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
replay: republish a recorded bag's messages on their topics with the original timing and QoS.

`ros2 bag play` is not installable here; this plays the recorder's bags (or any
rosbag2 bag rosbags can read) so a run can be watched or fed to another stack:

    replay BAG [--rate 2.0] [--topics map pose ...] [--wait-subscribers 1] [--ros-args ...]

The bag is read completely before anything is published, so a missing,
truncated or unreadable bag, or one with a message type that is not installed,
fails with one clear line and exit code 2 without publishing half a run. Each
topic is published with the QoS recorded in the bag's metadata (the map
transient-local) as raw CDR bytes, in recorded order, spaced by the recorded
time differences divided by `--rate` (0 = as fast as possible).
"""

from __future__ import annotations

from artplan_ros.nodes._signals import install_early

if __name__ == '__main__':
    install_early()     # before the slow imports: a signal now still gives exit 0

import argparse  # noqa: I100 (after install_early on purpose)
import gc
from pathlib import Path
import sys
import time

from artplan_ros.nodes.common import (ArtNode, init_ros, msg_class, Param, SPIN_PERIOD,
                                      startup_failed, StartupError, stop_on_signals)
from artplan_ros.nodes.recorder import qos_from_rosbags
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import remove_ros_args

_DEFAULT_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)


class BagError(Exception):
    """A bag that cannot be replayed; the message says why."""


def read_bag(path: str | Path, topics: list[str] | None = None):
    """Read every message up front: [(topic, type, qos, [(t_ns, bytes), ...])]; BagError if bad."""
    from rosbags.rosbag2 import Reader
    from rosbags.rosbag2.errors import ReaderError

    path = Path(path)
    if not path.exists():
        raise BagError(f'bag {path} does not exist')
    if path.is_file():
        raise BagError(f'{path} is a file; give the bag folder (the one holding metadata.yaml)')
    if not (path / 'metadata.yaml').is_file():
        raise BagError(f'bag {path} has no metadata.yaml: not a rosbag2 bag, or the recording was '
                       'interrupted before the recorder closed it')
    try:
        reader = Reader(path)
        reader.open()
    except (ReaderError, OSError, ValueError, KeyError) as exc:
        raise BagError(
            f'bag {path} cannot be opened: it is truncated or damaged ({exc})') from None
    try:
        conns = [c for c in reader.connections
                 if not topics or c.topic in topics or c.topic.rsplit('/', 1)[-1] in topics]
        if topics and not conns:
            have = sorted({c.topic for c in reader.connections})
            raise BagError(f'bag {path} has none of the topics {topics}; it has {have}')
        out = {}
        for c in conns:
            try:
                cls = msg_class(c.msgtype)
            except (ImportError, AttributeError, ValueError):
                raise BagError(f'bag {path}: topic {c.topic} has message type {c.msgtype}, which '
                               f'is not '
                               'installed here (build and source its interface package)') from None
            qos_list = getattr(c.ext, 'offered_qos_profiles', None) or []
            qos = qos_from_rosbags(qos_list[0]) if qos_list else _DEFAULT_QOS
            out[c.id] = [c.topic, cls, qos, []]
        try:
            msgs = []
            for c, t, data in reader.messages(connections=conns):
                msgs.append((t, c.id, bytes(data)))
        except Exception as exc:  # noqa: BLE001 - any storage error means a damaged bag
            raise BagError(
                f'bag {path} is truncated or damaged: {type(exc).__name__}: {exc}') from None
        expected = sum(c.msgcount for c in conns)
        if len(msgs) != expected:
            raise BagError(f'bag {path} is truncated: metadata lists {expected} messages, '
                           f'the storage holds {len(msgs)}')
    finally:
        reader.close()
    msgs.sort(key=lambda m: m[0])
    return out, msgs


class ReplayNode(ArtNode):
    """Publishes the pre-read messages of a bag with their recorded QoS and timing."""

    PARAMS = [Param('linger', 0.5, 'seconds to stay up after the last message so it is delivered',
                    0.0, 3600.0)]

    def __init__(self, stop, *, args, **kw) -> None:
        super().__init__('replay', stop, **kw)
        self.args = args
        try:
            self.conns, self.msgs = read_bag(args.bag, args.topics)
        except BagError as exc:
            raise StartupError(str(exc)) from None
        self.pubs = {cid: self.create_publisher(cls, topic, qos)
                     for cid, (topic, cls, qos, _) in self.conns.items()}
        self.get_logger().info(f'replaying {len(self.msgs)} messages on {len(self.pubs)} topics '
                               f'from {args.bag} at rate {args.rate}')

    def run(self, ex) -> None:
        args = self.args
        if args.wait_subscribers > 0:
            ok = self.spin_until(
                ex,
                lambda: all(
                    p.get_subscription_count() >= args.wait_subscribers for p in self.pubs.values()
                ),
                args.wait_timeout,
            )
            if not ok:
                slow = [p.topic_name for p in self.pubs.values()
                        if p.get_subscription_count() < args.wait_subscribers]
                self.get_logger().warning(f'waited {args.wait_timeout:.1f} s for subscribers; '
                                          f'starting without them on {slow}')
        if not self.msgs:
            self.done = True
            return
        t0 = self.msgs[0][0]
        wall0 = time.monotonic()
        rate = args.rate
        for t, cid, data in self.msgs:
            if rate > 0:
                due = wall0 + (t - t0) / 1e9 / rate
                while not self.stop.is_set():
                    left = due - time.monotonic()
                    if left <= 0:
                        break
                    ex.spin_once(
                        timeout_sec=SPIN_PERIOD) if left > SPIN_PERIOD else time.sleep(left)
            if self.stop.is_set():
                return
            self.pubs[cid].publish(data)
        self.spin_until(ex, lambda: False, self.p['linger'])
        self.done = True


def parse_args(argv: list[str]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog='replay', description=__doc__.strip().split('\n\n')[0])
    ap.add_argument('bag', help='bag folder (holding metadata.yaml and the .mcap file)')
    ap.add_argument('--rate', type=float, default=1.0,
                    help='time factor: 2 = twice as fast, 0 = no waits')
    ap.add_argument('--topics', nargs='+', default=None,
                    help='replay only these topics (full or last name)')
    ap.add_argument('--wait-subscribers', type=int, default=0,
                    help='wait until every topic has this many subscribers before starting')
    ap.add_argument('--wait-timeout', type=float, default=10.0,
                    help='bound of that wait in seconds')
    args = ap.parse_args(argv)
    if not (args.rate >= 0 and args.rate < 1e6):
        ap.error(f'--rate must be >= 0, got {args.rate}')
    return args


def main(args: list[str] | None = None) -> int:
    """`ros2 run artplan_ros replay BAG`: exit 0 after the bag or Ctrl-C, 2 on a bad start."""
    argv = list(sys.argv if args is None else args)
    options = parse_args(remove_ros_args(argv)[1:])
    stop = stop_on_signals()
    try:
        init_ros(argv)
        node = ReplayNode(stop, args=options)
    except StartupError as exc:
        return startup_failed('replay', exc)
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
