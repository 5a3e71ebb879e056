# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Property-based fuzzing: the scenario parser and the knowledge loader accept or refuse, never crash.

The only allowed outcomes are a valid result or the documented error
(`ScenarioError`, `KnowledgeFileError`); anything else fails the test.
"""

from __future__ import annotations

import functools
import json

from artplan_ros.core.generator import generate_smoke_set, generate_training_set
from artplan_ros.core.scenarios import dump_scenarios, parse_scenarios, Scenario, ScenarioError
from hypothesis import example, given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest

FUZZ = settings(max_examples=150, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@functools.lru_cache(maxsize=None)
def _valid_scenario_text() -> str:
    return dump_scenarios(generate_smoke_set() + generate_training_set()[:3])


def _mutations(base: bytes):
    """Random edits of `base`: truncate, flip, insert, delete, duplicate a slice."""
    n = len(base)
    pos = st.integers(0, max(n - 1, 0))
    edit = st.one_of(
        st.tuples(st.just('truncate'), pos, st.just(0)),
        st.tuples(st.just('flip'), pos, st.integers(1, 255)),
        st.tuples(st.just('set'), pos, st.integers(0, 255)),
        st.tuples(st.just('insert'), pos, st.integers(0, 255)),
        st.tuples(st.just('delete'), pos, st.integers(1, 64)),
        st.tuples(st.just('dup'), pos, st.integers(1, 64)),
    )
    return st.lists(edit, min_size=1, max_size=4)


def _apply(base: bytes, edits) -> bytes:
    b = bytearray(base)
    for kind, p, v in edits:
        p = min(p, max(len(b) - 1, 0))
        if kind == 'truncate':
            del b[p:]
        elif kind == 'flip' and b:
            b[p] ^= v
        elif kind == 'set' and b:
            b[p] = v
        elif kind == 'insert':
            b.insert(p, v)
        elif kind == 'delete':
            del b[p:p + v]
        elif kind == 'dup':
            b[p:p] = b[p:p + v]
    return bytes(b)


def _parse_or_refuse(text: str) -> None:
    try:
        out = parse_scenarios(text, source='fuzz.yaml')
    except ScenarioError as exc:
        assert str(exc).startswith('fuzz.yaml'), f'error does not name the source: {exc}'
        return
    assert isinstance(out, list)
    for s in out:
        assert isinstance(s, Scenario)
        assert s.grid.dtype == bool and s.grid.ndim == 2
        assert not s.grid[s.start] and not s.grid[s.goal] and s.start != s.goal


# ---------------------------------------------------------------------------
# scenario parser


def test_valid_scenario_text_parses():
    """The mutation base is itself valid, so mutations start from a real file."""
    assert len(parse_scenarios(_valid_scenario_text())) >= 4


@FUZZ
@given(st.binary(max_size=2000))
@example(b'scenarios: [2001-02-30]')          # PyYAML raised a bare ValueError
@example(b'[' * 3000)                          # PyYAML recursed past the limit
@example(b'scenarios:\n- {name: a, map: 2001-13-01}')
@example(b'!!python/object/apply:os.system [echo hi]')
def test_scenario_parser_random_bytes(data):
    """Random bytes (as text): scenarios or ScenarioError."""
    _parse_or_refuse(data.decode('utf-8', errors='replace'))


@FUZZ
@given(st.text(alphabet=st.sampled_from(list(".#SG\n :-|[]{}&*!'\"name map scenarios paradigm")),
               max_size=600))
def test_scenario_parser_random_text_of_format_tokens(text):
    """Text built from the format's own tokens reaches the deeper checks."""
    _parse_or_refuse(text)


@FUZZ
@given(st.data())
def test_scenario_parser_mutated_valid_file(data):
    """Random edits of a valid scenario file: scenarios or ScenarioError."""
    base = _valid_scenario_text().encode()
    edits = data.draw(_mutations(base))
    _parse_or_refuse(_apply(base, edits).decode('utf-8', errors='replace'))


# ---------------------------------------------------------------------------
# knowledge loader


@functools.lru_cache(maxsize=None)
def _valid_knowledge_bytes() -> bytes:
    from artplan_ros.core.persistence import encode_state
    from knowledge_helpers import trained_experience
    return encode_state(trained_experience(episodes=6).to_state())


def _load_or_refuse(data: bytes) -> None:
    from artplan_ros.core.persistence import check_state, decode_state, KnowledgeFileError
    try:
        state = decode_state(data, source='fuzz.knowledge')
    except KnowledgeFileError as exc:
        assert str(exc).startswith('fuzz.knowledge: '), f'error does not name the file: {exc}'
        return
    check_state(state)               # a result is a fully valid state
    from artplan_ros.core.experience import Experience
    Experience.from_state(state)


def test_valid_knowledge_bytes_load():
    """The mutation base is itself a valid knowledge file with classes and plans."""
    from artplan_ros.core.persistence import decode_state
    state = decode_state(_valid_knowledge_bytes())
    assert state['plans'] and state['episodes'] == 6


@FUZZ
@given(st.binary(max_size=4000))
@example(b'')
@example(b'{"format": "artplan-knowledge", "version": 1, "sha256": 0, "experience": NaN}')
@example(b'{"format": "artplan-knowledge", "format": "x"}')
@example(b'\x80\x04\x95')                     # a pickle header
@example(b'[' * 100000)
def test_knowledge_loader_random_bytes(data):
    """Random bytes: a valid experience or KnowledgeFileError."""
    _load_or_refuse(data)


@FUZZ
@given(st.data())
def test_knowledge_loader_mutated_valid_file(data):
    """Random byte edits of a valid knowledge file: valid or KnowledgeFileError."""
    base = _valid_knowledge_bytes()
    _load_or_refuse(_apply(base, data.draw(_mutations(base))))


def _json_paths(tree, prefix=()):
    yield prefix
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from _json_paths(v, prefix + (k,))
    elif isinstance(tree, list):
        for i, v in enumerate(tree):
            yield from _json_paths(v, prefix + (i,))


_JSON_VALUES = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(2**70), 2**70)
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=20),
    lambda kids: st.lists(kids, max_size=3)
    | st.dictionaries(st.text(max_size=8), kids, max_size=3),
    max_leaves=6,
)


@FUZZ
@given(st.data())
def test_knowledge_loader_structural_mutation_with_fixed_checksum(data):
    """Replace/delete one JSON node and recompute the checksum: the deep checks must catch it."""
    import hashlib

    from artplan_ros.core.persistence import _canonical
    doc = json.loads(_valid_knowledge_bytes())
    paths = [p for p in _json_paths(doc['experience']) if p]
    path = data.draw(st.sampled_from(paths))
    parent = doc['experience']
    for k in path[:-1]:
        parent = parent[k]
    if data.draw(st.booleans()) and isinstance(parent, dict):
        del parent[path[-1]]
    else:
        parent[path[-1]] = data.draw(_JSON_VALUES)
    doc['sha256'] = hashlib.sha256(_canonical(doc['experience'])).hexdigest()
    _load_or_refuse(json.dumps(doc).encode())


@pytest.mark.parametrize('seed', range(3))
def test_knowledge_loader_array_value_mutation(seed):
    """Valid base64 of altered array bytes (checksum fixed up): valid or refused, never a crash."""
    import base64
    import hashlib

    from artplan_ros.core.persistence import _canonical
    rng = np.random.default_rng(seed)
    doc = json.loads(_valid_knowledge_bytes())
    arrays = [(p, n) for p, n in _nodes(doc['experience'])
              if isinstance(n, dict) and '__ndarray__' in n]
    assert arrays
    for _, node in arrays:
        raw = bytearray(base64.b64decode(node['base64']))
        for _ in range(3):
            if raw:
                raw[int(rng.integers(len(raw)))] = int(rng.integers(256))
        node['base64'] = base64.b64encode(bytes(raw)).decode()
    doc['sha256'] = hashlib.sha256(_canonical(doc['experience'])).hexdigest()
    _load_or_refuse(json.dumps(doc).encode())


def _nodes(tree, prefix=()):
    yield prefix, tree
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from _nodes(v, prefix + (k,))
    elif isinstance(tree, list):
        for i, v in enumerate(tree):
            yield from _nodes(v, prefix + (i,))
