# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Early SIGINT/SIGTERM capture, before the slow rclpy imports of a node program.

A node program imports rclpy and the message packages (about a second). A
signal in that window would kill it with the default action (exit 130/143);
installing these handlers first records the signal instead, and
`common.stop_on_signals` then sets the stop flag at once (the node exits 0). Only
tiny standard-library imports here. The same early moment gives OpenBLAS one thread
(lean_imports.one_blas_thread: its spinning workers cost every node's start).
"""

from __future__ import annotations

import signal

from artplan_ros.lean_imports import one_blas_thread

#: signals received before common.stop_on_signals took over
PENDING: list[int] = []


def _record(signum, _frame) -> None:
    PENDING.append(signum)


def install_early() -> None:
    """Record SIGINT/SIGTERM from now on (common.stop_on_signals replaces these handlers)."""
    one_blas_thread()           # before numpy: no spinning BLAS workers (lean_imports)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _record)
