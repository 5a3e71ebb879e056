# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Run isolation for the nodes: the run id every artplan_msgs message carries, and throttled logs.

Each graph run puts its nodes under a namespace of its own (`/artplan/<run id>`,
graph.py) and gives every node the parameter `run_id`. The nodes stamp it on
every artplan_msgs message and request they send (`RunGuard.stamp`) and drop
any that carries another run's id (`RunGuard.accepts`), with one throttled
log line per kind of message; standard messages (a map, a goal pose) carry no
id and are accepted as before. `ThrottledLog` keeps a flood of identical
warnings (stray sensor_flags, say) to one line per key and period, with the
count of the ones it held back.
"""

from __future__ import annotations

import time

from artplan_ros.nodes.common import Param

RUN_ID_PARAM = Param('run_id', '', 'id of the graph run (graph.py sets it): artplan messages and '
                                   'requests of another run are dropped; empty = a graph started '
                                   'by hand')

#: seconds between two log lines of one throttled key
THROTTLE_PERIOD = 5.0


class ThrottledLog:
    """warning(key, text): a key's first line at once, then at most one per `period` seconds."""

    def __init__(self, logger, period: float = THROTTLE_PERIOD) -> None:
        self.logger, self.period = logger, period
        self._last: dict[str, float] = {}
        self._held: dict[str, int] = {}

    def warning(self, key: str, text: str) -> bool:
        """Log `text` unless `key` was logged less than `period` ago; True if a line is written."""
        now = time.monotonic()
        last = self._last.get(key)
        if last is not None and now - last < self.period:
            self._held[key] = self._held.get(key, 0) + 1
            return False
        held = self._held.pop(key, 0)
        more = f' ({held} more like it in the last {now - last:.0f} s)' if held else ''
        self._last[key] = now
        self.logger.warning(text + more)
        return True


class RunGuard:
    """The node's run id: stamp outgoing artplan messages, drop incoming ones of another run."""

    def __init__(self, node, run_id: str, log: ThrottledLog | None = None) -> None:
        self.run_id = str(run_id)
        self.log = log or ThrottledLog(node.get_logger())

    def stamp(self, msg):
        msg.run_id = self.run_id
        return msg

    def accepts(self, what: str, msg) -> bool:
        """Tell whether a message or request is of this run; else log one throttled line."""
        other = msg.run_id
        if other == self.run_id:
            return True
        self.log.warning(f'run:{what}', f'dropped {what} of run {other!r}: this node belongs to '
                                        f'run '
                                        f'{self.run_id!r} (another graph on this domain?)')
        return False

    def refusal(self, what: str, msg) -> str | None:
        """Return the refusal text for a request of another run, else None (logged throttled)."""
        if self.accepts(what, msg):
            return None
        return f'request of run {msg.run_id!r} refused: this node belongs to run {self.run_id!r}'
