# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""core/ledger.py: the ticket checks, duplicates, resume, the ledger in the knowledge file."""

from __future__ import annotations

import json
import random

from artplan_ros.core.ledger import CommitRefused, MAX_RUNS, rng_from_text, rng_to_text, RunLedger
from artplan_ros.core.persistence import (KnowledgeFileError, load_knowledge, load_state,
                                          save_knowledge, save_state)
from knowledge_helpers import trained_experience
import pytest

START, GOAL = (9, 2), (0, 5)        # Manhattan distance 12


def _issued(ledger=None, episode=0, class_id=3):
    ledger = ledger or RunLedger()
    return ledger, ledger.issue('run_a', '/r', 'run', episode, class_id, START, GOAL)


def test_an_honest_commit_is_new_and_every_forgery_is_refused_with_its_reason():
    ledger, t = _issued()
    ok = {
        'run_id': 'run_a',
        'robot': '/r',
        'phase': 'run',
        'episode': 0,
        'ticket': t.number,
        'class_id': 3,
        'path_length': 12,
        'reached_goal': True,
    }
    assert ledger.check_commit(**ok) == 'new'
    cases = {
        'ticket': ({'ticket': t.number + 1}, 'stale ticket'),
        'run': ({'run_id': 'run_b'}, "given to run 'run_a', not 'run_b'"),
        'robot': ({'robot': '/x'}, "given to robot '/r', not '/x'"),
        'phase': ({'phase': 'test'}, "given to phase 'run', not 'test'"),
        'episode': ({'episode': 1}, 'given to episode 0, not 1'),
        'class': ({'class_id': -1}, 'class -1 is not the class 3'),
        'short path': ({'path_length': 11}, 'path length 11 is shorter than the Manhattan '
                                            'distance 12'),
        'rng': ({'rng_state': '[1, 2'}, 'malformed random generator state'),
        'row': ({'result_json': '[1]'}, 'result row must be a JSON object'),
    }
    for what, (kw, words) in cases.items():
        with pytest.raises(CommitRefused, match=words.replace('(', r'\(').replace(')', r'\)')):
            ledger.check_commit(**{**ok, **kw})
    # an episode that did not reach the goal changes no k: its length is not checked
    assert ledger.check_commit(**{**ok, 'path_length': 0, 'reached_goal': False}) == 'new'


def test_a_recorded_episode_is_a_duplicate_and_resume_hands_back_its_state():
    ledger, t = _issued()
    rng = random.Random(5)
    rng.random()
    state = rng_to_text(rng)
    ledger.record('run_a', '/r', 'run', 0, t.number, state, json.dumps({'index': 0}), True, 0.5, 1)
    assert ledger.check_commit('run_a', '/r', 'run', 0, t.number, 3, 12, True) == 'duplicate'
    assert ledger.answer('run_a', '/r', 'run', 0) == (True, 0.5, 1)
    with pytest.raises(
        CommitRefused, match='stale ticket'
    ):  # the ticket is closed for any other episode
        ledger.check_commit('run_a', '/r', 'run', 1, t.number, 3, 12, True)
    committed, got_state, rows = ledger.resume('run_a', '/r', 'run')
    assert committed == [0] and json.loads(
        rows[0]) == {'index': 0, 'knowledge_level': 0.5, 'n_classes': 1}
    again = random.Random(0)
    rng_from_text(again, got_state)
    assert again.random() == rng.random()
    assert ledger.resume('run_a', '/r', 'test') == ([], '', [])


def test_a_new_classify_replaces_the_streams_open_ticket():
    ledger, first = _issued()
    _, second = _issued(ledger, episode=0)
    with pytest.raises(CommitRefused, match='stale ticket'):
        ledger.check_commit('run_a', '/r', 'run', 0, first.number, 3, 12, True)
    assert ledger.check_commit('run_a', '/r', 'run', 0, second.number, 3, 12, True) == 'new'


def test_only_the_newest_result_rows_are_kept():
    ledger = RunLedger()
    for ep in range(10):
        t = ledger.issue('run_a', '/r', 'run', ep, 0, START, GOAL)
        ledger.record('run_a', '/r', 'run', ep, t.number, '',
                      json.dumps({'index': ep}), False, 0.0, 1)
    committed, _, rows = ledger.resume('run_a', '/r', 'run')
    assert committed == list(range(10))
    assert [json.loads(r)['index'] if r else None for r in rows] == [None] * 6 + [6, 7, 8, 9]


def test_only_the_most_recent_runs_are_kept():
    ledger = RunLedger()
    for i in range(MAX_RUNS + 3):
        t = ledger.issue(f'run_{i}', '/r', 'run', 0, 0, START, GOAL)
        ledger.record(f'run_{i}', '/r', 'run', 0, t.number, '', '', False, 0.0, 1)
    assert list(ledger.runs) == [f'run_{i}' for i in range(3, MAX_RUNS + 3)]


def test_the_ledger_is_saved_with_the_experience_and_a_bad_one_is_refused(tmp_path):
    exp = trained_experience(episodes=2)
    t = exp.ledger.issue('run_a', '/r', 'run', 0, 0, START, GOAL)
    exp.ledger.record('run_a', '/r', 'run', 0, t.number,
                      rng_to_text(random.Random(1)), '', False, 0.0, 1)
    path = tmp_path / 'k.json'
    save_knowledge(path, exp)
    back = load_knowledge(path)
    assert (
        back.ledger.runs == exp.ledger.runs and back.ledger.tickets == {}
    )  # tickets are not saved
    state = load_state(path)
    stream = state['runs']['run_a']['/r|run']
    stream.update(committed=[0, 0], answers=stream['answers'] * 2, results=stream['results'] * 2)
    with pytest.raises(KnowledgeFileError, match='distinct episode numbers'):
        save_state(tmp_path / 'bad.json', state)
    plain = trained_experience(episodes=2)
    assert 'runs' not in plain.to_state()          # an in-process experience stays as it was
