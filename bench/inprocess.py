# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The in-process experiment as a user runs it: `artplan experiment --engine inprocess`.

    python -m bench.inprocess [--runs 5] [--baseline REF] [--no-write]

The README's command (seed 0, the default sets, `python -m artplan_ros experiment
--engine inprocess --out DIR`) in this tree and in the baseline (`git archive REF`,
default: the merge base with main), interleaved so both see the same load, warm
caches (bytecode, numba, code_cache: one run of each first; each tree's bytecode
compiled by compileall first, as pip does for an installed package: with
PYTHONDONTWRITEBYTECODE set, as on this machine, no run writes it and every run
compiled the package from source). This tree runs twice per
round: with its kept figures (the same command again) and with them removed first
(figures drawn), and so does the baseline. Per run: the command's wall, and the CPU
seconds of the command and every process it started; every run's outputs are compared
with the baseline's (results.json without its times, the figures, knowledge.csv and the
knowledge files, byte for byte). Target: the command's wall <= 1 s (issue 16).
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

from bench.common import md_table, REPO, report, verdict
from bench.startup import baseline_tree, merge_base

#: results.json keys that differ between two runs of the same experiment (times, folders)
_VARYING = ('wall_time_s', 'phase_wall_time_s', 'out', 'data', 'test_files')


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _figures_kept(tree: Path) -> list[Path]:
    return sorted((tree / 'artplan_ros' / '__pycache__').glob('figure-[678]-*.bin'))


def run_once(tree: Path, out: Path, cold_figures: bool = False) -> tuple[float, float, float]:
    """Run the command in `tree` into `out`; (wall s, CPU s, load average at its start)."""
    if cold_figures:
        for f in _figures_kept(tree):
            f.unlink()
    shutil.rmtree(out, ignore_errors=True)
    env = dict(os.environ, PYTHONPATH=str(tree))
    load = os.getloadavg()[0]
    cpu0, t0 = _children_cpu(), time.perf_counter()
    p = subprocess.run([sys.executable, '-m', 'artplan_ros', 'experiment', '--engine',
                        'inprocess', '--out', str(out)], cwd=tree, env=env,
                       stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=600)
    wall, cpu = time.perf_counter() - t0, _children_cpu() - cpu0
    if p.returncode != 0 or 'warning' in p.stderr:
        raise RuntimeError(f'experiment in {tree} failed or warned: {p.stderr[-2000:]}')
    return wall, cpu, load


def compile_bytecode(tree: Path) -> None:
    """Write the bytecode of `tree`'s package (compileall writes it whatever the environment)."""
    subprocess.run([sys.executable, '-m', 'compileall', '-q', str(tree / 'artplan_ros')],
                   check=True, capture_output=True)


def _strip(doc):
    if isinstance(doc, dict):
        return {k: _strip(v) for k, v in doc.items() if k not in _VARYING}
    if isinstance(doc, list):
        return [_strip(v) for v in doc]
    return doc


def differences(a: Path, b: Path) -> list[str]:
    """Return what differs between two experiment outputs (nothing: the same results)."""
    diff = []
    ra, rb = (json.loads((d / 'results.json').read_text()) for d in (a, b))
    if _strip(ra) != _strip(rb) or list(ra['summary']) != list(rb['summary']):
        diff.append('results.json')
    for f in sorted(x.relative_to(a) for x in a.rglob('*') if x.is_file()):
        if f.name in ('results.json', 'report.md') or f.suffix == '.lock':
            continue
        if not (b / f).is_file() or (a / f).read_bytes() != (b / f).read_bytes():
            diff.append(str(f))
    return diff


def _verdict(diffs: dict[str, list[str]], name: str) -> str:
    if name not in diffs:
        return 'reference'
    return 'same' if not diffs[name] else 'DIFFERENT: ' + ', '.join(sorted(set(diffs[name])))


def _against_baseline(got: dict, baseline: str | None) -> list[list[str]]:
    """Rows: this tree's median wall and CPU over the baseline's, figures kept and drawn."""
    if not baseline:
        return []
    rows = []
    for case, mine, base in (('kept', 'this tree, figures kept', f'baseline {baseline[:12]}'),
                             ('drawn', 'this tree, figures drawn',
                              f'baseline {baseline[:12]}, figures drawn')):
        wall = [statistics.median(r[0] for r in got[n]) for n in (mine, base)]
        cpu = [statistics.median(r[1] for r in got[n]) for n in (mine, base)]
        rows.append([f'this tree / baseline, figures {case} (wall; CPU)',
                     f'{wall[0] / wall[1]:.2f}x; {cpu[0] / cpu[1]:.2f}x', 'reference'])
    return rows


def run(runs: int, baseline: str | None, write: bool) -> dict:
    """Measure (see the module docstring), print and append the section; the numbers."""
    with tempfile.TemporaryDirectory(prefix='bench-inprocess-') as tmp:
        work = Path(tmp)
        trees = {'this tree, figures kept': (REPO, False),
                 'this tree, figures drawn': (REPO, True)}
        if baseline:
            base = baseline_tree(baseline, work / 'base')
            trees = {f'baseline {baseline[:12]}': (base, False),
                     f'baseline {baseline[:12]}, figures drawn': (base, True), **trees}
        for tree in dict.fromkeys(tree for tree, _ in trees.values()):
            compile_bytecode(tree)
        for name, (tree, cold) in trees.items():        # warm: bytecode, numba, code_cache
            run_once(tree, work / 'warm', cold)
        got: dict[str, list[tuple[float, float, float]]] = {name: [] for name in trees}
        diffs: dict[str, list[str]] = {}
        for i in range(runs):
            for j, (name, (tree, cold)) in enumerate(trees.items()):
                got[name].append(run_once(tree, work / f'out-{j}', cold))
            if baseline:
                for j, name in list(enumerate(trees))[1:]:
                    diffs.setdefault(name, []).extend(
                        differences(work / 'out-0', work / f'out-{j}'))
    rows = []
    for name, v in got.items():
        walls, cpus, loads = zip(*v)
        rows.append([name, f'{min(walls):.2f}', f'{statistics.median(walls):.2f}',
                     f'{statistics.median(cpus):.2f}', ', '.join(f'{w:.2f}' for w in walls),
                     ', '.join(f'{x:.1f}' for x in loads),
                     _verdict(diffs, name) if baseline else '-'])
    body = [f'`python -m artplan_ros experiment --engine inprocess --out DIR` (seed 0), {runs} '
            'interleaved rounds, warm caches; wall and CPU (the command and every process '
            'it started) in seconds, the load average (1 min) at the start of each run, and '
            "the outputs compared with the baseline's (results.json without its times, "
            'figures, knowledge.csv, knowledge files):', '',
            md_table(['code', 'best wall', 'median wall', 'median CPU', 'walls', 'load',
                      'outputs'], rows), '']
    kept = statistics.median(w for w, _, _ in got['this tree, figures kept'])
    drawn = statistics.median(w for w, _, _ in got['this tree, figures drawn'])
    body += [md_table(['target', 'measured (median wall)', 'verdict'], [
        ['in process <= 1 s, figures kept (the same command again)', f'{kept:.2f} s',
         verdict(kept <= 1.0)],
        ['in process <= 1 s, figures drawn', f'{drawn:.2f} s', verdict(drawn <= 1.0)],
        *_against_baseline(got, baseline)]), '',
        'Machine: a shared 2-core VM, loaded by other work while this ran; the walls move '
        'with that load (see the load column).']
    report('In-process experiment wall (issue 16)', '\n'.join(body), 'bench.inprocess', write)
    return {'runs': got, 'differences': diffs}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='bench.inprocess',
                                 description=__doc__.strip().split('\n')[0])
    ap.add_argument('--runs', type=int, default=5, help='interleaved rounds (default 5)')
    ap.add_argument('--baseline', default='', help='git ref to compare with (default: the '
                    'merge base with main; "none" for this tree only)')
    ap.add_argument('--no-write', action='store_true', help='do not append to BENCHMARKS.md')
    a = ap.parse_args(argv)
    ref = a.baseline or merge_base()
    run(max(1, a.runs), None if ref in ('', 'none') else ref, not a.no_write)
    return 0


if __name__ == '__main__':
    sys.exit(main())
