# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
A complete run survives a node that hangs at the stop: results.json, exit 0, a warning.

Real `artplan run` (graph engine, real processes over Fast DDS); the vision
process is frozen with SIGSTOP once the last episode's result is written, so
bringup has to kill it at the stop (as a node hung in DDS teardown would be).
"""

from __future__ import annotations

import json
import os
import signal
import time

import pytest
from rel_helpers import node_pid, piped, REPO

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SMOKE = REPO / 'config' / 'scenarios' / 'smoke.yaml'
EPISODES = 4


def _run_and_freeze_vision(out, env):
    """(exit code, stderr, frozen?) of one run whose vision is stopped after the last result."""
    proc = piped('artplan_ros', 'run', '--scenarios', str(SMOKE), '--engine', 'graph', '--out',
                 str(out), env=env)
    results = out / 'graph-results.jsonl'
    frozen = None
    deadline = time.monotonic() + 240
    try:
        while proc.poll() is None and time.monotonic() < deadline:
            if results.exists() and results.read_text().count('\n') >= EPISODES:
                frozen = node_pid('vision', str(out.resolve()))
                if frozen is not None:
                    os.kill(frozen, signal.SIGSTOP)
                break
            time.sleep(0.005)
        _, err = proc.communicate(timeout=240)
    finally:
        if proc.poll() is None:
            proc.kill()
        if frozen is not None:
            try:
                os.kill(frozen, signal.SIGKILL)
            except ProcessLookupError:
                pass
    return proc.returncode, err, frozen is not None


def test_a_vision_node_stopped_after_the_last_episode_leaves_results_and_exit_0(tmp_path, ros_env):
    for attempt in range(3):      # the freeze must land before vision has stopped by itself
        out = tmp_path / f'run{attempt}'
        code, err, frozen = _run_and_freeze_vision(out, ros_env)
        if frozen and 'did not stop' in (out / 'logs' / 'bringup.log').read_text():
            break
    else:
        pytest.fail('vision always stopped before it could be frozen')
    assert code == 0, err[-3000:]
    doc = json.loads((out / 'results.json').read_text())
    assert [e['index'] for e in doc['episodes']] == list(range(EPISODES))
    assert "artplan: warning: node 'vision' did not stop after the last episode and was killed; " \
           "the run's data are complete" in err, err[-3000:]
