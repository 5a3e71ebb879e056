# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""A node SIGKILLed mid graph run and started again: the run completes with the saved knowledge."""

from __future__ import annotations

import json
import time

from artplan_ros.core.generator import generate_training_set
from artplan_ros.core.persistence import load_knowledge
from artplan_ros.core.scenarios import dump_scenarios
import pytest
from rel_helpers import NodeProc

pytestmark = [pytest.mark.ros, pytest.mark.slow]

#: enough episodes that the kill lands mid-run: 10 took 0.6 s by 2026-12-17, and a run
#: that had finished before the kill left nothing to wait for (a flaky failure under load)
EPISODES = 60
KILL_AFTER = 3


def _results(path):
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def _wait(pred, timeout, what, logs):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if pred():
            return
        time.sleep(0.02)
    raise AssertionError(f'timed out waiting for {what}\n' + '\n'.join(
        f'--- {n.name} ---\n{n.text()[-1500:]}' for n in logs))


@pytest.mark.parametrize('victim,waiting_for', [
    ('recognizer', 'waiting for the recognizer to'),
    ('vision', 'waiting for'),
])
def test_node_killed_and_restarted_mid_run(victim, waiting_for, ros_env, tmp_path):
    """SIGKILL `victim` after a few episodes, restart it; the planner waits (bounded) and ends."""
    scen = tmp_path / 'train.yaml'
    scen.write_text(dump_scenarios(generate_training_set()[:EPISODES]), encoding='utf-8')
    know = tmp_path / 'robot.knowledge.json'
    results = tmp_path / 'results.jsonl'
    params = {
        'recognizer': {'knowledge_file': str(know)},
        'world': {'scenario_file': str(scen)},
        'vision': {},
        'planner': {'seed': 7, 'results_file': str(results), 'service_timeout': 1.0,
                    'step_timeout': 1.0, 'max_retries': 120, 'startup_timeout': 120.0},
    }
    nodes = {n: NodeProc(n, tmp_path, p, env=ros_env) for n, p in params.items()}
    try:
        _wait(lambda: len(_results(results)) >= KILL_AFTER,
              240, f'{KILL_AFTER} episodes', nodes.values())
        nodes[victim].kill9()
        killed_at = len(_results(results))
        assert killed_at < EPISODES, 'the run ended before the kill: nothing left to recover'
        saved = load_knowledge(know)            # what the victim had saved when it died
        mark = len(nodes['planner'].text())
        # the planner notices, waits with a bounded timeout and says what for
        line = nodes['planner'].wait_log(waiting_for, timeout=60, after=mark)
        assert victim in line and 'attempt' in line, line       # names the node and counts retries
        assert len(_results(results)) <= killed_at + 1      # no progress without the victim
        nodes[victim] = NodeProc(victim, tmp_path, params[victim], env=ros_env, tag='-restarted')
        if victim == 'recognizer':
            loaded = nodes[victim].wait_log('loaded knowledge from', timeout=120)
            assert f'{saved.n_classes} classes, {len(saved.library)} plans' in loaded, loaded
        assert nodes['planner'].wait_exit(300) == 0, nodes['planner'].text()[-3000:]
    finally:
        for n in nodes.values():
            n.stop()
    done = _results(results)
    assert [r['index'] for r in done] == list(range(EPISODES)), [r['index'] for r in done]
    final = load_knowledge(know)
    # every episode was committed exactly once: a commit repeated after the recognizer died is a
    # duplicate (the ledger in the knowledge file knows it), an episode whose ticket died is run
    # again
    assert final.episodes == EPISODES, final.episodes
    assert final.n_classes >= saved.n_classes and len(final.library) >= len(saved.library)
    assert done[-1]['n_classes'] == final.n_classes
