# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
A planner SIGKILLed mid-run and respawned (bringup --respawn) resumes where the recognizer is.

Real graph run (run_graph: bringup + node processes over Fast DDS), a real
SIGKILL of the planner process: the run ends with exactly one result row per
scenario, and the knowledge file equals that of an uninterrupted in-process run
of the same seed (the planner's random state came back with the resume).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import signal
import threading
import time

from artplan_ros.core.generator import generate_training_set
from artplan_ros.core.persistence import first_difference, load_state
from artplan_ros.core.scenarios import dump_scenarios
import pytest
from rel_helpers import node_pid

pytestmark = [pytest.mark.ros, pytest.mark.slow]

EPISODES = 60
SEED = 3


def rows(path: Path) -> list[dict]:
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def without_runs(state: dict) -> dict:
    return {k: v for k, v in state.items() if k != 'runs'}


def reference_knowledge(scen: Path, tmp: Path) -> dict:
    from artplan_ros.experiment import make_engine, run_file
    know = tmp / 'ref.knowledge.json'
    run_file(scen, make_engine('inprocess'), seed=SEED, out_dir=tmp / 'ref', knowledge=know)
    return load_state(know)


@pytest.mark.parametrize('victim', ['planner', 'world', 'vision', 'recognizer'])
def test_killed_and_respawned_node_gives_one_row_per_scenario_and_the_same_knowledge(
    victim, tmp_path, ros_env
):
    from artplan_ros.graph import run_graph

    scen = tmp_path / 'train.yaml'
    scen.write_text(dump_scenarios(generate_training_set()[:EPISODES]), encoding='utf-8')
    know, out = tmp_path / 'graph.knowledge.json', tmp_path / 'graph'
    box: dict = {}

    def go():
        try:
            box['results'] = run_graph(
                scen,
                seed=SEED,
                out_dir=out,
                knowledge=know,
                env=ros_env,
                respawn=victim,
                timeout=600,
                params={
                    'planner': {'service_timeout': 2.0, 'step_timeout': 1.0, 'max_retries': 60}
                },
            )
        except Exception as exc:  # noqa: BLE001 - reported below
            box['error'] = exc

    runner = threading.Thread(target=go)
    runner.start()
    results_file = out / 'graph-results.jsonl'
    deadline = time.monotonic() + 300
    while len(rows(results_file)) < 10 and time.monotonic() < deadline and runner.is_alive():
        time.sleep(0.05)
    assert len(rows(results_file)) >= 10, box
    time.sleep(0.01)                         # somewhere inside a later episode
    pid = node_pid(victim, str(out.resolve()))
    assert pid is not None, f'no {victim} process found'
    killed_after = len(rows(results_file))
    os.kill(pid, signal.SIGKILL)
    runner.join(600)
    assert not runner.is_alive() and 'error' not in box, box.get('error')

    assert killed_after < EPISODES, 'the kill came after the last episode: nothing was resumed'
    raw = [r['index'] for r in rows(results_file)]
    assert raw == list(range(EPISODES)), raw                     # one row per scenario, in order
    assert [r.index for r in box['results']] == list(range(EPISODES))
    bringup = (out / 'logs' / 'bringup.log').read_text()
    assert f"node '{victim}' exited with code -9; restarting it" in bringup, bringup
    planner_log = (out / 'logs' / 'planner.log').read_text()
    if victim == 'planner':
        assert 'resuming after episode' in planner_log
        assert 'memory of structures' in planner_log      # said, not lost silently
    elif (
        victim == 'recognizer'
    ):  # a classify ticket died with it, or a commit was answered by the new one
        assert 'waiting for the recognizer' in planner_log
    got, ref = load_state(know), reference_knowledge(scen, tmp_path)
    assert got['episodes'] == EPISODES
    assert first_difference(without_runs(
        got), ref) is None, first_difference(without_runs(got), ref)
