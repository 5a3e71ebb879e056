# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
What the program's start no longer does, and that it loses nothing.

numba does not import coverage in the program unless a measurement runs (lean_imports);
the shortest path lengths come from a table kept per scenario (core.shortest.lengths_of),
the lengths a search gives, and a run with them gives the episodes of a run without.
"""

from __future__ import annotations

from dataclasses import replace
import json
import os
from pathlib import Path
import subprocess
import sys
import time

from artplan_ros.core.engine import run_scenarios
from artplan_ros.core.experience import Experience
from artplan_ros.core.planner import Planner
from artplan_ros.core.scenarios import load_scenarios
from artplan_ros.core.shortest import (kept_lengths, lengths_of, scenario_digest,
                                       shortest_path_length)
from artplan_ros.core.vision import VisionSensor
import numpy as np
import pytest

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


@pytest.fixture
def own_table(monkeypatch):
    """Give the test a table of lengths of its own (removed after it): nothing kept before."""
    from artplan_ros import code_cache
    from artplan_ros.core import shortest

    name = f'shortest-test-{os.getpid()}-{time.monotonic_ns()}'
    monkeypatch.setattr(shortest, '_TABLE', name)
    yield name
    path = code_cache._path(name, '', '.json')
    if path is not None:
        path.unlink(missing_ok=True)


def test_the_kept_shortest_lengths_are_the_searched_ones(own_table):
    scenarios = load_scenarios(CONFIG / 'random.yaml')
    assert kept_lengths(scenarios) == [None] * len(scenarios)     # a table of its own
    searched = [shortest_path_length(s.grid, s.start, s.goal) for s in scenarios]
    assert lengths_of(scenarios) == searched
    assert kept_lengths(scenarios[::-1]) == searched[::-1]          # kept, whatever the order
    moved = scenarios[0]
    grid = np.array(moved.grid, copy=True)
    free = [tuple(c) for c in np.argwhere(~grid.astype(bool)) if tuple(c) not in
            (tuple(moved.start), tuple(moved.goal))]
    grid[free[0]] = 1                                       # one cell more is a new scenario
    changed = replace(moved, grid=grid)
    assert scenario_digest(changed) != scenario_digest(moved)
    assert kept_lengths([changed, moved]) == [None, searched[0]]
    assert lengths_of([changed]) == [shortest_path_length(grid, changed.start, changed.goal)]
    assert kept_lengths([changed]) == lengths_of([changed])


def test_known_lengths_give_the_episodes_of_a_search(tmp_path):
    scenarios = load_scenarios(CONFIG / 'training.yaml')[:12]

    def run(shortest):
        return [r.to_dict() for r in run_scenarios(
            scenarios, Planner(seed=2), Experience(), VisionSensor(), phase='p',
            shortest=shortest)]
    searched = run(None)
    assert run(lengths_of(scenarios)) == searched
    assert run([None] * len(scenarios)) == searched
    assert run([-5] * len(scenarios)) != searched           # the lengths are the ones used
