# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Regenerate the README's results table from a real `artplan experiment --seeds ...` run.

    python scripts/readme_results.py OUT_DIR --command "artplan experiment ..."

Copies the run's results.json summary to docs/results/summary.json (with the command that
produced it), its report.md to docs/results/report.md and its figures to docs/figures/, and
rewrites the block between the README's results markers. test/test_readme_results.py checks
that the README block is exactly what this script makes from docs/results/summary.json.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import shutil
import sys

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from artplan_ros.report import readme_results_block, replace_readme_block  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument('out_dir', type=Path, help="the experiment's output directory")
    ap.add_argument('--command', required=True, help='the command line that produced it')
    a = ap.parse_args(argv)
    summary = json.loads((a.out_dir / 'results.json').read_text(encoding='utf-8'))['summary']
    summary['readme_command'] = a.command
    results = REPO / 'docs' / 'results'
    results.mkdir(parents=True, exist_ok=True)
    (results / 'summary.json').write_text(json.dumps(summary, indent=1, sort_keys=True) + '\n',
                                          encoding='utf-8')
    shutil.copyfile(a.out_dir / 'report.md', results / 'report.md')
    for fig in a.out_dir.glob('fig*.png'):
        shutil.copyfile(fig, REPO / 'docs' / 'figures' / fig.name)
    readme = REPO / 'README.md'
    readme.write_text(replace_readme_block(readme.read_text(encoding='utf-8'),
                                           readme_results_block(summary)), encoding='utf-8')
    print(f'README results block and docs/results/ rewritten from {a.out_dir}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
