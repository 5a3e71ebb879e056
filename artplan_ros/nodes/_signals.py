"""Early SIGINT/SIGTERM capture, before the slow rclpy imports of a node program.

A node program imports rclpy and the message packages (about a second). A
signal in that window would kill it with the default action (exit 130/143);
installing these handlers first records the signal instead, and `run_node`
then exits 0 at once. Only tiny standard-library imports here.
"""

from __future__ import annotations

import signal

#: signals received before run_node took over
PENDING: list[int] = []


def _record(signum, _frame) -> None:
    PENDING.append(signum)


def install_early() -> None:
    """Record SIGINT/SIGTERM from now on (run_node replaces these handlers)."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _record)
