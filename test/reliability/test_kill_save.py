# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""kill -9 at random instants during knowledge saves: the file is the old or the new state."""

from __future__ import annotations

import functools
import os
import random

from artplan_ros.core.persistence import first_difference, load_state, normalize_state, save_state
from knowledge_helpers import experience_states, kill_child_at_random
import pytest

KILLS = 60


def _saver(path: str, states: list[dict], first: int, wfd: int) -> None:
    """Child: save states[first], states[first+1], ... back to back; report each finished save."""
    try:
        i = first
        while True:
            save_state(path, states[i % len(states)])
            os.write(wfd, f'{i}\n'.encode())
            i += 1
    finally:
        os._exit(0)


@pytest.mark.slow
def test_kill_minus_nine_during_saves_leaves_old_or_new_file(tmp_path):
    """>= 50 SIGKILLs of a saving child: the file loads and equals the state before or after."""
    states = [normalize_state(s) for s in experience_states(8)]
    path = tmp_path / 'robot.knowledge.json'
    save_state(path, states[0])
    rng = random.Random(20240607)
    last_done = 0
    outcomes = {'old': 0, 'new': 0, 'temp_left': 0}
    for kill in range(KILLS):
        done = kill_child_at_random(
            functools.partial(_saver, str(path), states, last_done + 1), rng, 0.25)
        if done:
            last_done = done[-1]
        if any(p.name.endswith('.tmp') for p in tmp_path.iterdir()):
            outcomes['temp_left'] += 1        # killed between temp creation and rename
        got = load_state(path)                 # must load: no torn file
        prev, new = states[last_done % len(states)], states[(last_done + 1) % len(states)]
        if first_difference(got, prev) is None:
            outcomes['old'] += 1
        else:
            diff = first_difference(got, new)
            assert (
                diff is None
            ), f'kill {kill}: file is neither state {last_done} nor {last_done + 1}: {diff}'
            outcomes['new'] += 1
            last_done += 1
    print(f'\n{KILLS} kills: {outcomes}')
    assert outcomes['old'] + outcomes['new'] == KILLS
    # the kills really landed inside saves (a temp file was in flight) at least once
    assert outcomes['temp_left'] > 0, outcomes
    # the next save after all those crashes cleans the stale temp files up
    save_state(path, states[0])
    assert [p.name for p in tmp_path.iterdir()] == [path.name]
