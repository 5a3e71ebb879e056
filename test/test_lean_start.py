# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
What the program's start no longer does, and that it loses nothing.

numba does not import coverage in the program unless a measurement runs, and OpenBLAS
starts no spinning worker threads (lean_imports); numba is
imported at the first call of a kernel, not with the ART modules (core/jit.py);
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


#: OpenBLAS's threads after numpy's import, and the variable, in a node program's start or not
_THREADS = """
import os, sys
if sys.argv[1] == 'node':
    from artplan_ros.nodes._signals import install_early
    install_early()
elif sys.argv[1] == 'numpy first':
    import numpy  # noqa: F401
    from artplan_ros.lean_imports import one_blas_thread
    assert one_blas_thread() is False             # too late: OpenBLAS has read the variables
import numpy  # noqa: F401
print(len(os.listdir('/proc/self/task')), os.environ.get('OPENBLAS_NUM_THREADS'))
"""


def _threads(mode: str, **env) -> tuple[int, str]:
    from artplan_ros.lean_imports import BLAS_THREAD_VARS

    env = {**{k: v for k, v in os.environ.items() if k not in BLAS_THREAD_VARS}, **env}
    p = subprocess.run([sys.executable, '-c', _THREADS, mode], capture_output=True, text=True,
                       timeout=120, env=env)
    assert p.returncode == 0, p.stderr
    n, value = p.stdout.split()
    return int(n), value


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason='OpenBLAS starts workers on 2+ cores')
def test_node_programs_start_openblas_without_worker_threads_unless_the_user_set_a_count():
    plain, _ = _threads('plain')
    assert plain > 1                                  # numpy alone: OpenBLAS's workers
    assert _threads('node') == (1, '1')               # a node program's start: no workers
    assert _threads('numpy first') == (plain, 'None')
    assert _threads('node', OMP_NUM_THREADS='2') == (plain, 'None')     # the user's choice


#: the ART modules imported, an empty network's first sample learned, then a kernel called
_LAZY = """
import json, sys
import numpy as np
from artplan_ros.core import art, ccs, jit, shadow
from artplan_ros.core.art import RECOGNIZER_DEFAULTS, ShadowedART
from artplan_ros.core.shadow import ring_levels
out = {'imported': 'numba' in sys.modules}
net = ShadowedART(**RECOGNIZER_DEFAULTS)
x = np.zeros((7, 7), dtype=np.uint8)
x[2:4, 1:5] = 1
net.learn(x)
out['first sample'] = 'numba' in sys.modules or jit.loaded()
levels = np.empty((7, 7), dtype=np.int64)
ring_levels(x.astype(bool), 2, True, levels)        # a kernel bound by name before the load
out['second sample'] = net.learn(np.eye(7, dtype=np.uint8)).class_id
out['loaded'] = 'numba' in sys.modules and jit.loaded()
out['kinds'] = sorted({type(v).__module__.split('.')[0] for m in (art, ccs, shadow)
                       for v in vars(m).values() if isinstance(v, jit.Kernel)
                       or type(v).__module__.startswith('numba')})
out['levels'] = levels.tolist() == shadow.dilated_levels(x, 2, True).tolist()
print(json.dumps(out))
"""


def test_numba_is_imported_at_the_first_kernel_call_not_with_the_art_modules():
    p = subprocess.run([sys.executable, '-c', _LAZY], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    got = json.loads(p.stdout.splitlines()[-1])
    assert got == {'imported': False, 'first sample': False, 'second sample': 1,
                   'loaded': True, 'kinds': ['numba'], 'levels': True}


#: a module of kernels that call each other, imported after numba is in use
_LATE = """
import sys
import numpy as np
from artplan_ros.core.art import ShadowedART
ShadowedART().learn_many(np.eye(5, dtype=np.uint8)[None])      # the kernels in use
sys.path.insert(0, sys.argv[1])
import late_kernels
print(late_kernels.outer(20), type(late_kernels.inner).__module__.split('.')[0])
"""
_LATE_MODULE = """
from artplan_ros.core.jit import njit


@njit(cache=False)
def inner(n):
    return n * 2


@njit
def outer(n):
    return inner(n) + 1
"""


def test_kernels_of_a_module_imported_after_the_load_call_each_other(tmp_path):
    (tmp_path / 'late_kernels.py').write_text(_LATE_MODULE)
    p = subprocess.run([sys.executable, '-c', _LATE, str(tmp_path)], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ['41', 'numba']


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
