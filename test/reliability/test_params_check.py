# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Parameter files are checked: a name no node would read is a warning naming the closest known name.

Real bringup processes (and, for the warning case, a real world node): with
`--strict` or `strict_params:=true` the warning is an error (exit 2) and no
node starts; identical warnings come once with their count.
"""

from __future__ import annotations

import signal
import time

import pytest
from rel_helpers import piped, REPO
import yaml

SMOKE = REPO / 'config' / 'scenarios' / 'smoke.yaml'
RHOO = (
    "parameter 'rhoo' in {f} (section '/**'): no node of the graph declares it; did you mean "
    "'rho'?")
TIMOUT = ("parameter 'step_timout' in {f} (section '/**/planner'): node 'planner' does not "
          'declare it; '
          "did you mean 'step_timeout'?")


def _typos(path):
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': {'rhoo': 0.8, 'rho': 0.9}},
                                    '/**/planner': {'ros__parameters': {'step_timout': 3.0}}}))
    return path


def bringup(*args, env=None):
    return piped('artplan_ros.nodes.bringup', *args, env=env)


@pytest.mark.parametrize('how', [['--strict'], ['-p', 'strict_params:=true']])
def test_strict_makes_an_unknown_name_an_error_before_any_node_starts(how, tmp_path):
    f = _typos(tmp_path / 'typos.yaml')
    logs = tmp_path / 'logs'
    p = bringup('--params-file', str(f), '--log-dir', str(logs), *how)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 2, err
    assert f'[bringup] error: {RHOO.format(f=f)}' in err.splitlines(), err
    assert f'[bringup] error: {TIMOUT.format(f=f)}' in err.splitlines(), err
    assert not list(logs.glob('*.log')), 'a node was started'


@pytest.mark.ros
@pytest.mark.slow
def test_a_misspelt_name_is_a_warning_naming_the_known_one_once(tmp_path, ros_env):
    f = _typos(tmp_path / 'typos.yaml')
    p = bringup('--params-file', str(f), '--params-file', str(f), '--nodes', 'world',
                '-p', f'scenario_file:={SMOKE}', '--log-dir', str(tmp_path / 'logs'), env=ros_env)
    deadline = time.monotonic() + 120
    log = tmp_path / 'logs' / 'world.log'
    while time.monotonic() < deadline and not (log.exists() and 'loaded' in log.read_text()):
        time.sleep(0.1)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 0, err
    lines = err.splitlines()
    assert f'[bringup] warning: {RHOO.format(f=f)} (2 times)' in lines, err
    assert f'[bringup] warning: {TIMOUT.format(f=f)} (2 times)' in lines, err
    assert sum('rhoo' in line for line in lines) == 1, err           # the repeat is throttled
    assert 'loaded 4 scenarios' in log.read_text()                   # the graph ran regardless
