# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Shared harness: machine facts, interleaved best-of timing, tables, BENCHMARKS.md sections."""

from __future__ import annotations

import datetime as _dt
import fcntl
import os
from pathlib import Path
import platform
import shlex
import sys
import time
from typing import Callable, Sequence

REPO = Path(__file__).resolve().parents[1]
BENCHMARKS_MD = REPO / 'BENCHMARKS.md'


def cpu_model() -> str:
    """Return the 'model name' line of /proc/cpuinfo (or the platform's processor string)."""
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.lower().startswith('model name'):
                return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or 'unknown'


def cores() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def machine_info() -> dict:
    """Date, cores, CPU model, Python and the load average when the run started."""
    try:
        load = '%.2f %.2f %.2f' % os.getloadavg()
    except OSError:
        load = '?'
    return {'date': _dt.datetime.now().astimezone().strftime('%Y-%m-%d %H:%M %Z'),
            'cores': cores(), 'cpu': cpu_model(), 'python': platform.python_version(),
            'load': load,
            'openblas': ', '.join(f"{k}={os.environ.get(k, 'unset')}"
                                  for k in ('OPENBLAS_CORETYPE', 'OPENBLAS_L2_SIZE'))}


def command_line(module: str | None = None) -> str:
    """Return the exact command that produced this run (module form)."""
    args = ''.join(' ' + shlex.quote(a) for a in sys.argv[1:])
    main = Path(sys.argv[0]).stem
    if module and main != module.rsplit('.', 1)[-1]:   # run from another benchmark (run_all)
        return f'python -m bench.{main}{args}  # its {module} part'
    return 'python -m ' + (module or main) + args


def timed(fn: Callable[[], object], clock: Callable[[], float] = time.perf_counter
          ) -> tuple[float, object]:
    """(seconds, result) of one call, by `clock` (default: wall time)."""
    t0 = clock()
    out = fn()
    return clock() - t0, out


def interleaved_best(contenders: Sequence[tuple[str, Callable[[], object]]], repeats: int,
                     rounds: dict | None = None,
                     clock: Callable[[], float] = time.perf_counter
                     ) -> dict[str, tuple[float, object]]:
    """
    Return the best-of-`repeats` wall time per contender, interleaved.

    Best-of-`repeats` wall time (or `clock`'s, e.g. time.process_time) per contender;
    contenders alternate (order rotates each round) so load from other processes hits all
    of them alike. `rounds` (a dict, when given) gets each contender's time of every round,
    for ratios paired by round.
    """
    best: dict[str, tuple[float, object]] = {}
    items = list(contenders)
    for r in range(repeats):
        order = items[r % len(items):] + items[:r % len(items)]
        for name, fn in order:
            t, out = timed(fn, clock)
            if rounds is not None:
                rounds.setdefault(name, []).append(t)
            if name not in best or t < best[name][0]:
                best[name] = (t, out)
    return best


def md_table(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    """Return a Markdown table."""
    def cell(v):
        if isinstance(v, float):
            return f'{v:.3g}' if abs(v) < 1000 else f'{v:,.0f}'
        return str(v)
    out = ['| ' + ' | '.join(headers) + ' |', '|' + '|'.join(' --- ' for _ in headers) + '|']
    out += ['| ' + ' | '.join(cell(v) for v in row) + ' |' for row in rows]
    return '\n'.join(out)


def section(title: str, command: str, body: str, info: dict | None = None) -> str:
    """Return a dated BENCHMARKS.md section: title, machine line, command, body."""
    info = info or machine_info()
    return (f"\n## {title} ({info['date']})\n\n"
            f"Machine: {info['cores']} cores, {info['cpu']}, Python {info['python']}, "
            f"load average at start {info['load']}, {info['openblas']}.\n\n"
            f'Command: `{command}`\n\n{body.rstrip()}\n')


def append_benchmarks(text: str, path: Path = BENCHMARKS_MD) -> None:
    """Append a section to BENCHMARKS.md under an exclusive lock (others append too)."""
    with open(path, 'a+', encoding='utf-8') as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        fh.seek(0, os.SEEK_END)
        if fh.tell() == 0:
            fh.write('# Benchmarks\n\nDated sections appended by `python -m bench.<name>`; '
                     'every claim is a ratio measured side by side in one run.\n')
        fh.write(text)
        fcntl.flock(fh, fcntl.LOCK_UN)


def report(title: str, body: str, module: str, write: bool = True) -> str:
    """Print the section and (unless write is False) append it to BENCHMARKS.md."""
    text = section(title, command_line(module), body)
    print(text)
    if write:
        append_benchmarks(text)
    return text


def verdict(ok: bool) -> str:
    return 'met' if ok else 'MISSED'
