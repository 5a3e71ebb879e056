# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
live: the running graph served to Foxglove over the Foxglove WebSocket protocol (foxglove-sdk).

It subscribes (raw CDR, no decoding) to the topics a viewer wants (map, goal,
pose, path, structure_view, sensor_flags, action_plan, episode_event and
episode_result, which carries k and N per episode) and logs each message on a
Foxglove channel of the same name with the ROS 2 schema (`ros2msg`, the
definition text rosbag2 writes) and `cdr` encoding, so Foxglove decodes them
as it decodes a bag. The server listens on `live_host:live_port`
(localhost by default). A client that subscribes later gets the last message of
each latched topic (map, goal, structure view, plan, event) at once, as a late
ROS subscriber would. Once every served topic but `map` (which may come from
another stack) has a publisher, it publishes the latched `live_ready`
(std_msgs/Empty); bringup --live makes the planner wait for it
(`wait_for_live`), so a short run is not over before the view has seen it. No TF
is published (there is no tf2_msgs wheel): poses are PoseStamped in frame `map`,
which Foxglove's 3D panel shows in that frame.
"""

from __future__ import annotations

from artplan_ros.nodes._signals import install_early

if __name__ == '__main__':
    install_early()     # before the slow imports: a signal now still gives exit 0

import gc  # noqa: I100 (after install_early on purpose)
import os
import sys
import time

from artplan_ros.nodes.common import (ArtNode, init_ros, Param, QOS_LATCHED, startup_failed,
                                      StartupError, stop_on_signals, TOPIC_BY_NAME)
from artplan_ros.nodes.recorder import make_typestore, msg_class
import foxglove
import rclpy
from rclpy.executors import ExternalShutdownException
from std_msgs.msg import Empty

#: the topics served, in the order a viewer's panels use them
LIVE_TOPICS = ('map', 'goal', 'pose', 'path', 'structure_view', 'sensor_flags', 'action_plan',
               'episode_event', 'episode_result')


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
        Param(
            'live_nice',
            10,
            'CPU niceness added to this process: a viewer yields the CPU to '
            'the '
            'lock-step ring on a loaded machine (0 = as the other nodes)',
            0,
            19,
        ),
    ]

    def __init__(self, stop, **kw) -> None:
        super().__init__('live', stop, **kw)
        if self.p['live_nice']:
            os.nice(self.p['live_nice'])
        store = make_typestore()
        self.last: dict[int, bytes] = {}            # channel id -> last message of a latched topic
        self.channels = {}
        self.counts: dict[str, int] = {}
        self._subs = []
        listener = _Listener(self)
        try:
            self.server = foxglove.start_server(name='artplan', host=self.p['live_host'],
                                                port=self.p['live_port'], server_listener=listener)
        except Exception as exc:  # noqa: BLE001 - e.g. the port is taken
            raise StartupError(f"cannot start the Foxglove server on {self.p['live_host']}:"
                               f"{self.p['live_port']}: {exc}") from None
        for name in LIVE_TOPICS:
            topic = TOPIC_BY_NAME[name]
            full = self.resolve_topic_name(name)
            text, _ = store.generate_msgdef(topic.type, ros_version=2)
            ch = foxglove.Channel(full, schema=foxglove.Schema(name=topic.type, encoding='ros2msg',
                                                               data=text.encode()),
                                  message_encoding='cdr')
            self.channels[ch.id()] = ch
            latched = topic.qos.durability == QOS_LATCHED.durability
            self._subs.append(
                self.create_subscription(
                    msg_class(topic.type),
                    name,
                    self._forward(ch, latched, full),
                    topic.qos,
                    raw=True,
                )
            )
        self._ready_pub = self.create_publisher(Empty, 'live_ready', QOS_LATCHED)
        self._ready_timer = self.create_timer(0.05, self._check_ready)
        self.get_logger().info(f"Foxglove WebSocket server on ws://{self.p['live_host']}:"
                               f"{self.p['live_port']} ({len(self.channels)} channels)")

    def _check_ready(self) -> None:
        if all(
            sub.get_publisher_count() > 0
            for name, sub in zip(LIVE_TOPICS, self._subs)
            if name != 'map'
        ):
            self._ready_pub.publish(Empty())
            self.get_logger().info('every served topic has a publisher; live ready')
            self._ready_timer.cancel()

    def _forward(self, ch, latched: bool, name: str):
        cid = ch.id()
        last = self.last
        counts = self.counts
        counts[name] = 0

        def on_msg(data: bytes) -> None:
            if latched:
                last[cid] = data
            ch.log(data, log_time=time.time_ns())
            counts[name] += 1
        return on_msg

    def resend_latched(self, channel_id: int) -> None:
        """Give a client that subscribed the current value of a latched topic."""
        data = self.last.get(channel_id)
        ch = self.channels.get(channel_id)
        if data is not None and ch is not None:
            ch.log(data, log_time=time.time_ns())

    def on_shutdown(self) -> None:
        self.server.stop()
        self.get_logger().info('forwarded ' + ', '.join(f'{k} {v}' for k, v in self.counts.items())
                               + f'; CPU {time.process_time():.2f} s')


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
