# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
What the in-process experiment no longer does at its start, and that it loses nothing.

numba does not import coverage in the program unless a measurement runs (lean_imports);
the shortest path lengths come from a table kept per set of scenarios (experiment.py
shortest_lengths), the lengths a search gives, and a run with them gives the episodes of
a run without.
"""

from __future__ import annotations

from dataclasses import replace
import json
import os
from pathlib import Path
import subprocess
import sys

from artplan_ros.core.engine import run_scenarios
from artplan_ros.core.experience import Experience
from artplan_ros.core.planner import Planner
from artplan_ros.core.scenarios import load_scenarios
from artplan_ros.core.shortest import shortest_path_length
from artplan_ros.core.vision import VisionSensor
from artplan_ros.experiment import scenario_digest, shortest_lengths
import numpy as np

CONFIG = Path(__file__).resolve().parents[1] / 'config' / 'scenarios'

#: after the program's start (or not), numba loaded: is coverage loaded too?
_PROBE = """
import json, sys
if sys.argv[1] == 'program':
    from artplan_ros import cli
    sys.argv = ['artplan', 'cluster', sys.argv[2], '--mode', 'shadowed', '--json']
    assert cli.main() == 0
elif sys.argv[1] == 'measured':
    import coverage                      # as a running measurement has it
    from artplan_ros.lean_imports import skip_idle_coverage
    assert skip_idle_coverage() is False
    import numba  # noqa: F401
else:
    import numba  # noqa: F401
from numba.misc import coverage_support
print(json.dumps({'loaded': sys.modules.get('coverage') is not None,
                  'numba sees it': coverage_support.coverage_available}))
"""


def _probe(mode: str, tmp_path: Path) -> dict:
    grids = tmp_path / 'grids.npz'
    rng = np.random.default_rng(0)
    np.savez(grids, grids=(rng.random((4, 6, 6)) < 0.3).astype(np.uint8))
    env = {k: v for k, v in os.environ.items() if not k.startswith('COVERAGE_')}
    p = subprocess.run([sys.executable, '-c', _PROBE, mode, str(grids)], capture_output=True,
                       text=True, timeout=300, env=env)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.splitlines()[-1])


def test_the_program_loads_numba_without_coverage_unless_a_measurement_runs(tmp_path):
    assert _probe('plain', tmp_path) == {'loaded': True, 'numba sees it': True}   # installed
    assert _probe('program', tmp_path) == {'loaded': False, 'numba sees it': False}
    assert _probe('measured', tmp_path) == {'loaded': True, 'numba sees it': True}


def test_the_kept_shortest_lengths_are_the_searched_ones(tmp_path):
    scenarios = load_scenarios(CONFIG / 'random.yaml')
    table = shortest_lengths(scenarios)
    assert table == shortest_lengths(scenarios[::-1])       # one set, whatever the order
    for s in scenarios:
        assert table[scenario_digest(s)] == shortest_path_length(s.grid, s.start, s.goal)
    moved = scenarios[0]
    grid = np.array(moved.grid, copy=True)
    free = [tuple(c) for c in np.argwhere(~grid.astype(bool)) if tuple(c) not in
            (tuple(moved.start), tuple(moved.goal))]
    grid[free[0]] = 1                                       # one cell more is a new scenario
    changed = replace(moved, grid=grid)
    assert scenario_digest(changed) != scenario_digest(moved)
    assert (shortest_lengths([changed])[scenario_digest(changed)]
            == shortest_path_length(grid, changed.start, changed.goal))


def test_known_lengths_give_the_episodes_of_a_search(tmp_path):
    scenarios = load_scenarios(CONFIG / 'training.yaml')[:12]
    table = shortest_lengths(scenarios)

    def run(shortest):
        return [r.to_dict() for r in run_scenarios(
            scenarios, Planner(seed=2), Experience(), VisionSensor(), phase='p',
            shortest=shortest)]
    searched = run(None)
    assert run([table[scenario_digest(s)] for s in scenarios]) == searched
    assert run([None] * len(scenarios)) == searched
    assert run([-5] * len(scenarios)) != searched           # the lengths are the ones used
