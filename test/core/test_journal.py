# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The knowledge journal: a record per commit replays to the state held in memory; damage is named.

Real files, real experiences (ART, planner, ledger), real SIGKILLs of a committing
child process: whatever a commit acknowledged is in the file and journal afterwards.
"""

from __future__ import annotations

import functools
import json
import os
import random

from artplan_ros.core import journal
from artplan_ros.core.engine import run_episode
from artplan_ros.core.experience import Experience
from artplan_ros.core.journal import apply, diff, KnowledgeStore, read_journal
from artplan_ros.core.ledger import rng_to_text
from artplan_ros.core.persistence import (decode_state, first_difference, journal_path,
                                          KnowledgeFileError, load_state, normalize_state,
                                          save_state)
from artplan_ros.core.planner import Planner
from artplan_ros.core.vision import VisionSensor
from knowledge_helpers import _scenarios, kill_child_at_random
import numpy as np
import pytest

RUN = 'run_journal_test'


def _serve(exp: Experience, planner: Planner, vision: VisionSensor, i: int,
           rng: random.Random) -> None:
    """One episode as the recognizer serves it: recall, commit, and the ledger's record."""
    sc = _scenarios()[i % len(_scenarios())]
    res = run_episode(sc, planner, exp, vision, index=i)
    t = exp.ledger.issue(RUN, 'r', 'train', i, res.class_id, sc.start, sc.goal)
    rng.random()
    exp.ledger.record(RUN, 'r', 'train', i, t.number, rng_to_text(rng),
                      json.dumps({'index': i, 'path_length': int(res.path_length)}), True,
                      exp.knowledge_level(), exp.n_classes)


@functools.lru_cache(maxsize=None)
def _served_states(count: int) -> tuple:
    """Normalised states after 1..count served episodes (each differs from the one before)."""
    exp, planner, vision, rng = Experience(), Planner(seed=3), VisionSensor(), random.Random(9)
    out = []
    for i in range(count):
        _serve(exp, planner, vision, i, rng)
        out.append(normalize_state(exp.to_state()))
    return tuple(out)


class _Held:
    """An experience whose state is given (for a store driven with precomputed states)."""

    def __init__(self, state: dict) -> None:
        self.state = state

    def to_state(self) -> dict:
        return self.state


def _check(got: dict, want: dict, what: str) -> None:
    d = first_difference(got, want)
    assert d is None, f'{what}: {d}'


def test_each_commit_is_a_small_record_that_a_load_replays_exactly(tmp_path, monkeypatch):
    monkeypatch.setattr(journal, 'COMPACT_RATIO', 1.5)   # several full saves in 40 commits
    path = tmp_path / 'robot.knowledge.json'
    store = KnowledgeStore(path)
    exp, _ = store.load(Experience)
    planner, vision, rng = Planner(seed=3), VisionSensor(), random.Random(9)
    records, full_saves = 0, 0
    for i in range(40):
        _serve(exp, planner, vision, i, rng)
        before = store.pending
        store.commit(exp)
        if store.pending == before + 1:
            records += 1
            line = journal_path(path).read_bytes().splitlines()[-1]
            assert len(line) < path.stat().st_size / 2, 'a record is not a difference'
        else:
            full_saves += 1
            assert store.pending == 0 and not journal_path(path).exists()
        _check(load_state(path), normalize_state(exp.to_state()), f'after commit {i}')
    assert records >= 20 and full_saves >= 3, (records, full_saves)
    # the file alone is an older save: the journal carries the commits after it
    assert store.pending > 0
    assert decode_state(path.read_bytes())['episodes'] < exp.episodes == 40
    # a load through the store gives the experience back and makes one full save of it
    again, loaded = KnowledgeStore(path).load(Experience)
    assert loaded and not journal_path(path).exists()
    _check(normalize_state(again.to_state()), normalize_state(exp.to_state()), 'reloaded')


def _kinds_of_change() -> list[tuple]:
    a = np.arange(12, dtype=np.float64).reshape(4, 3)
    grown = np.vstack([a, [[9.5, 8.5, 7.5]]])
    changed = a.copy()
    changed[2, 1] = -0.0 if a[2, 1] == 0 else 0.25
    signed_zero = np.zeros((3, 2))
    signed_zero[1, 0] = -0.0
    text = 'x' * 300 + '[1,2,3]' + 'y' * 300
    return [
        ({'k': 1, 'gone': 2}, {'k': 1, 'new': [1, 2]}),
        ({'l': [1, 2, 3]}, {'l': [1, 2, 3, 4]}),
        ({'l': [1, 2, 3, 4]}, {'l': [1, 2]}),
        ({'l': ['a', 'b', 'c', 'd']}, {'l': ['a', '', 'c', 'd', 'e']}),
        ({'l': [[True, 1.5, 2]]}, {'l': ((True, 1.5, 2), (False, 0.5, 3))}),
        ({'n': 1}, {'n': np.int64(2)}),
        ({'n': 1}, {'n': True}),
        ({'n': 1}, {'n': 1.0}),
        ({'w': a}, {'w': grown}),
        ({'w': a}, {'w': changed}),
        ({'w': a}, {'w': a[:2].copy()}),
        ({'w': a}, {'w': a.astype(np.float32)}),
        ({'w': a}, {'w': a.reshape(3, 4).copy()}),
        ({'w': np.zeros((3, 2))}, {'w': signed_zero}),
        ({'c': np.arange(4)}, {'c': np.arange(5)}),
        ({'w': np.zeros((0, 3))}, {'w': np.ones((1, 3))}),       # an empty network's first
        ({'c': np.zeros(0, dtype=np.int64)}, {'c': np.ones(1, dtype=np.int64)}),
        ({'w': np.zeros((2, 0))}, {'w': np.zeros((3, 0))}),
        ({'t': text}, {'t': text.replace('[1,2,3]', '[1,2,4,5]')}),
        ({'t': text}, {'t': text[::-1]}),
        ({'d': {'x': {'y': [1]}}}, {'d': {'x': {'y': [1], 'z': 'q'}}}),
    ]


@pytest.mark.parametrize('old,new', _kinds_of_change())
def test_a_patch_turns_the_old_state_into_the_new_one(old, new):
    old = normalize_state(old)
    patch = diff(old, new)
    assert patch is not None, 'a change was missed'
    got = apply(old, json.loads(json.dumps(patch)))
    _check(got, normalize_state(new), json.dumps(patch)[:300])
    assert diff(normalize_state(new), new) is None


def _journal_of(tmp_path, commits: int):
    """Return a knowledge file after one full save and `commits` journal records, the states."""
    states = _served_states(commits + 1)
    path = tmp_path / 'robot.knowledge.json'
    store = KnowledgeStore(path)
    for s in states:
        store.commit(_Held(s))
    assert store.pending == commits
    store.close()
    return path, states


def test_a_torn_last_record_is_reported_and_the_records_before_it_kept(tmp_path):
    path, states = _journal_of(tmp_path, 3)
    jp = journal_path(path)
    whole = jp.read_bytes()
    last = whole.rstrip(b'\n').rfind(b'\n') + 1
    for name, data in (('cut short', whole[:last + (len(whole) - last) // 2]),
                       ('damaged', whole[:-40] + b'#' * 39 + b'\n')):
        jp.write_bytes(data)
        told = []
        _check(load_state(path, warn=told.append), states[2], name)
        assert len(told) == 1 and str(jp) in told[0] and 'record 3' in told[0], told
        assert 'cut short and is ignored' in told[0] and '2 record(s) before it are kept' \
            in told[0], told[0]
    # the store's load keeps the two records (a full save) and drops the torn one
    told = []
    exp, loaded = KnowledgeStore(path, warn=told.append).load(Experience)
    assert loaded and not jp.exists() and told
    _check(load_state(path), states[2], 'after the full save')


def test_damage_before_the_last_record_refuses_the_journal_and_changes_nothing(tmp_path):
    path, _ = _journal_of(tmp_path, 3)
    jp = journal_path(path)
    lines = jp.read_bytes().split(b'\n')
    lines[1] = lines[1].replace(b'"seq":1', b'"seq":7')
    jp.write_bytes(b'\n'.join(lines))
    before = (path.read_bytes(), jp.read_bytes())
    for load in (lambda: load_state(path), lambda: KnowledgeStore(path).load(Experience)):
        with pytest.raises(KnowledgeFileError) as err:
            load()
        text = str(err.value)
        assert text.startswith(f'{jp}: record 1 (line 2) of 3: record number 7, expected 1'), text
        assert 'move the journal away' in text
        assert (path.read_bytes(), jp.read_bytes()) == before


def test_a_journal_of_another_save_is_ignored_and_kept_aside(tmp_path):
    path, states = _journal_of(tmp_path, 2)
    jp = journal_path(path)
    old_journal = jp.read_bytes()
    save_state(path, states[1])                 # a full save (say, by hand) of another state
    assert not jp.exists()
    jp.write_bytes(old_journal)                 # a journal left from before it
    told = []
    _check(load_state(path, warn=told.append), states[1], 'stale journal applied')
    assert len(told) == 1 and 'extend another save' in told[0], told
    told = []
    KnowledgeStore(path, warn=told.append).load(Experience)
    aside = [p for p in tmp_path.iterdir() if p.name.endswith('.stale')]
    assert len(aside) == 1 and aside[0].read_bytes() == old_journal, aside
    assert not jp.exists() and any('kept as' in t for t in told), told
    # a journal without its file (the file moved away to start fresh) is kept aside too
    (tmp_path / 'b').mkdir()
    path2, _ = _journal_of(tmp_path / 'b', 1)
    path2.unlink()
    kept = journal_path(path2).read_bytes()
    exp, loaded = KnowledgeStore(path2, warn=told.append).load(Experience)
    assert not loaded and exp.episodes == 0 and not journal_path(path2).exists()
    assert [p.read_bytes() for p in path2.parent.iterdir() if p.name.endswith('.stale')] == [kept]


def test_a_full_save_removes_the_journal_and_an_old_style_file_loads_as_before(tmp_path):
    path, states = _journal_of(tmp_path, 2)
    save_state(path, states[2])
    assert not journal_path(path).exists() and read_journal(path) is None
    _check(load_state(path), states[2], 'plain file')


def _committer(path: str, states: tuple, first: int, wfd: int) -> None:
    """Child: load (recovering the journal), then commit states[first], ...; report each."""
    try:
        store = KnowledgeStore(path)
        store.load(Experience)
        i = first
        while True:
            store.commit(_Held(states[i % len(states)]))
            os.write(wfd, f'{i}\n'.encode())      # acknowledged
            i += 1
    finally:
        os._exit(0)


@pytest.mark.slow
def test_sigkill_at_random_instants_never_loses_an_acknowledged_commit(tmp_path, monkeypatch):
    """>= 50 SIGKILLs of a committing child: the files hold its last acknowledged commit."""
    monkeypatch.setattr(journal, 'COMPACT_RATIO', 1.0)   # full saves among the kills too
    states = _served_states(24)
    path = tmp_path / 'robot.knowledge.json'
    save_state(path, states[0])
    rng = random.Random(20261216)
    last = 0
    outcomes = {'acknowledged': 0, 'one more': 0, 'records': 0}
    for kill in range(60):
        done = kill_child_at_random(
            functools.partial(_committer, str(path), states, last + 1), rng, 0.3)
        if done:
            last = done[-1]
        found = read_journal(path)
        if found is not None and found.patches:
            outcomes['records'] += 1                 # the commits since the full save
        got = load_state(path, warn=lambda text: None)
        if first_difference(got, states[last % len(states)]) is None:
            outcomes['acknowledged'] += 1
        else:
            d = first_difference(got, states[(last + 1) % len(states)])
            assert d is None, f'kill {kill}: neither commit {last} nor {last + 1}: {d}'
            outcomes['one more'] += 1                # written, killed before it was reported
            last += 1
    assert outcomes['acknowledged'] + outcomes['one more'] == 60, outcomes
    assert outcomes['records'] > 0 and last >= 30, (outcomes, last)
