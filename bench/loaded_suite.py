# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The test suite on a busy machine: `make test` three times in a row beside two CPU-bound processes.

    python -m bench.loaded_suite [--runs 3] [--burners 2] [--no-write] [-- PYTEST ARGS ...]

Starts `--burners` processes that spin a core each (a Python busy loop, own
process group), runs `make test` (with PYTEST_ARGS when given) `--runs` times,
stops the burners (also when interrupted) and reports each run's exit code,
wall time and pytest's summary line. Target: every run passes. Appends a
section to BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import shlex
import signal
import subprocess
import sys
import tempfile
import time

from bench.common import md_table, REPO, report, verdict

BURN = 'while True:\n    pass\n'


def start_burners(n: int) -> list[subprocess.Popen]:
    return [subprocess.Popen([sys.executable, '-c', BURN], stdin=subprocess.DEVNULL,
                             start_new_session=True) for _ in range(n)]


def stop_burners(procs: list[subprocess.Popen]) -> None:
    for p in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
        p.wait()


def summary_line(output: str) -> str:
    """Return pytest's last '=== N passed ... ===' line (or the last line)."""
    lines = [ln.strip('= ').strip() for ln in output.splitlines() if ln.strip()]
    hits = [ln for ln in lines if ' passed' in ln or ' failed' in ln or ' error' in ln]
    return (hits or lines or ['(no output)'])[-1]


def failed_tests(output: str) -> list[str]:
    """Return the node ids of pytest's 'FAILED ...' / 'ERROR ...' summary lines."""
    return [ln.split(' ', 1)[1].split(' - ', 1)[0] for ln in output.splitlines()
            if ln.startswith(('FAILED ', 'ERROR ')) and len(ln.split()) > 1]


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    pytest_args: list[str] = []
    if '--' in argv:
        i = argv.index('--')
        argv, pytest_args = argv[:i], argv[i + 1:]
    ap = argparse.ArgumentParser(prog='bench.loaded_suite',
                                 description=__doc__.strip().split('\n\n')[0])
    ap.add_argument('--runs', type=int, default=3)
    ap.add_argument('--burners', type=int, default=2, help='CPU-bound processes beside the suite')
    ap.add_argument('--no-write', action='store_true',
                    help='print only, do not append to BENCHMARKS.md')
    args = ap.parse_args(argv)
    cmd = ['make', 'test'] + ([f'PYTEST_ARGS={shlex.join(pytest_args)}'] if pytest_args else [])
    rows = []
    logs = Path(tempfile.mkdtemp(prefix='loaded_suite-'))   # a failed run's whole output
    burners = start_burners(args.burners)
    try:
        for i in range(args.runs):
            t0 = time.perf_counter()
            p = subprocess.run(cmd, cwd=REPO, stdin=subprocess.DEVNULL,
                               capture_output=True, text=True)
            wall = time.perf_counter() - t0
            out = p.stdout + p.stderr
            failed = ', '.join(failed_tests(out)) or '-'
            rows.append([i + 1, p.returncode, f'{wall:.0f}', summary_line(out), failed,
                         verdict(p.returncode == 0)])
            kept = ''
            if p.returncode != 0:
                log = logs / f'run-{i + 1}.log'
                log.write_text(out, encoding='utf-8')
                kept = f' (output: {log})'
            print(
                f'run {i + 1}/{args.runs}: exit {p.returncode} in {wall:.0f} s: '
                f'{rows[-1][3]}{kept}',
                flush=True,
            )
    finally:
        stop_burners(burners)
    passed = sum(r[1] == 0 for r in rows)
    body = '\n'.join([
        f'`{shlex.join(cmd)}` {args.runs} times in a row beside {args.burners} CPU-bound '
        f'processes '
        f'(a Python busy loop each): {passed} of {len(rows)} runs passed.', '',
        md_table(['run', 'exit code', 'wall s', 'pytest summary', 'failed tests', 'passed'],
                 rows)])
    report('Test suite on a busy machine (bench/loaded_suite.py)', body, 'bench.loaded_suite',
           write=not args.no_write)
    return 0 if passed == len(rows) else 1


if __name__ == '__main__':
    sys.exit(main())
