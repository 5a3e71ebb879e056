# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The README's results table is made from a real run and names its command.

It is what scripts/readme_results.py makes from that run's summary
(docs/results/summary.json).
"""

from __future__ import annotations

import json

from artplan_ros.report import README_BEGIN as BEGIN
from artplan_ros.report import README_END as END
from artplan_ros.report import readme_results_block
from artplan_ros.report import replace_readme_block as replace_block
from conftest import REPO
import pytest


def _block(readme: str) -> str:
    return readme.partition(BEGIN)[2].partition(END)[0].strip('\n')


def test_readme_results_block_is_generated_from_the_committed_run():
    summary = json.loads((REPO / 'docs' / 'results' / 'summary.json').read_text())
    readme = (REPO / 'README.md').read_text()
    assert _block(readme) == readme_results_block(summary), (
        "README's results block differs from docs/results/summary.json: regenerate it with "
        'scripts/readme_results.py from a real run')
    command = summary['readme_command']
    assert command.startswith('artplan experiment ') and '--seeds' in command
    assert f'Command: `{command}`' in _block(readme)
    assert len(summary['per_seed']) >= 5 and summary['engine'] in ('graph', 'inprocess')


def test_a_hand_edited_table_is_caught():
    summary = json.loads((REPO / 'docs' / 'results' / 'summary.json').read_text())
    block = readme_results_block(summary)
    edited = block.replace('| Classes formed, organised order (134 samples) | 15 |',
                           '| Classes formed, organised order (134 samples) | 15 | 15.000 ± 0.000 '
                           '|'
                           ' <!--', 1)
    readme = replace_block(f'x\n{BEGIN}\nold\n{END}\ny\n', edited)
    assert _block(readme) != block
    assert replace_block(readme, block).startswith(f'x\n{BEGIN}\n{block}\n{END}')


def test_a_readme_without_markers_is_refused():
    with pytest.raises(ValueError, match='no results markers'):
        replace_block('no markers', 'x')
