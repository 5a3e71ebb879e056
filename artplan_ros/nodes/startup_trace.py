# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Start-up trace: where a graph's first second goes (bench/startup.py reads it).

With ARTPLAN_STARTUP_TRACE=<file> in the environment, every node program and
bringup append one line per start-up milestone to that file:
`<unix time> <pid> <program> <event> <CPU s>`, the last the CPU seconds the
process had used by then (every thread; less moved by other work than the times);
the first line of a process is its `process-start` (from /proc: when the kernel
created it, before Python ran; CPU 0).
Without the variable `mark` does nothing. Only the standard library here: it
is imported before the slow imports of a node.
"""

from __future__ import annotations

import os
from pathlib import Path
import sys
import time

ENV = 'ARTPLAN_STARTUP_TRACE'
_started: list[bool] = []


def program() -> str:
    """Return the running program's name: the node module's stem (world, planner, bringup...)."""
    return Path(sys.argv[0]).stem if sys.argv and sys.argv[0] else 'python'


def process_start_time() -> float | None:
    """Return the unix time the kernel created this process (10 ms resolution), or None."""
    try:
        stat = Path('/proc/self/stat').read_text()
        ticks = int(stat.rsplit(')', 1)[1].split()[19])       # field 22: starttime
        age = time.clock_gettime(time.CLOCK_BOOTTIME) - ticks / os.sysconf('SC_CLK_TCK')
    except (OSError, ValueError, IndexError, AttributeError):
        return None
    return time.time() - age


def mark(event: str, who: str | None = None) -> None:
    """Append `event` of this process to the trace file (nothing unless ARTPLAN_STARTUP_TRACE)."""
    path = os.environ.get(ENV)
    if not path:
        return
    who = who or program()
    lines = []
    if not _started:
        _started.append(True)
        start = process_start_time()
        if start is not None:
            lines.append(f'{start:.6f} {os.getpid()} {who} process-start 0\n')
    lines.append(f'{time.time():.6f} {os.getpid()} {who} {event} {time.process_time():.4f}\n')
    try:
        with open(path, 'a', encoding='utf-8') as fh:
            fh.write(''.join(lines))
    except OSError:
        pass
