# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The scenario YAML format: round trip and rejection of malformed files."""

from artplan_ros.core.scenarios import dump_scenarios, parse_scenarios, ScenarioError
import numpy as np
import pytest

GOOD = """
scenarios:
- name: a
  paradigm: wall
  map: |
    ..G..
    .....
    .###.
    .....
    ..S..
"""


def _one(map_text: str, name: str = 'bad') -> str:
    body = '\n'.join('    ' + r for r in map_text.strip().splitlines())
    return f'scenarios:\n- name: {name}\n  map: |\n{body}\n'


def test_parse_good():
    (s,) = parse_scenarios(GOOD, source='good.yaml')
    assert s.name == 'a' and s.paradigm == 'wall'
    assert s.start == (4, 2) and s.goal == (0, 2)
    assert s.grid.dtype == np.bool_ and s.grid.shape == (5, 5)
    assert s.grid[2, 1:4].all() and s.grid.sum() == 3


def test_round_trip():
    scen = parse_scenarios(GOOD)
    assert parse_scenarios(dump_scenarios(scen)) == scen


@pytest.mark.parametrize('text, words', [
    ('..G..\n.....\n.###\n.....\n..S..', ['ragged', 'row 2']),
    ('..G..\n.....\n.#x#.\n.....\n..S..', ['unknown character', 'x']),
    ('..G..\n.....\n.....\n.....\n.....', ['exactly one S', 'found 0']),
    ('..G..\n.....\n.S...\n.....\n..S..', ['exactly one S', 'found 2']),
    ('..G.G\n.....\n.....\n.....\n..S..', ['exactly one G', 'found 2']),
    ('..G\n...\n..S', ['3x3']),
])
def test_malformed_map_names_file_scenario_problem(text, words):
    with pytest.raises(ScenarioError) as err:
        parse_scenarios(_one(text, 'broken'), source='maps.yaml')
    msg = str(err.value)
    assert 'maps.yaml' in msg and 'broken' in msg
    for w in words:
        assert w in msg


def test_start_inside_obstacle_cannot_be_written():
    # S and # share a cell only by replacing one another: the S is then missing
    with pytest.raises(ScenarioError, match='exactly one S'):
        parse_scenarios(_one('..G..\n.....\n.....\n.....\n..#..'))


@pytest.mark.parametrize('text, words', [
    ('[]', ['top-level list']),
    ('scenarios:\n- map: |\n    ..G..\n', ['#0', 'name']),
    ('scenarios:\n- name: x\n', ["'x'", "missing 'map'"]),
    ('scenarios: [: bad', ['not valid YAML']),
])
def test_malformed_file(text, words):
    with pytest.raises(ScenarioError) as err:
        parse_scenarios(text, source='f.yaml')
    assert 'f.yaml' in str(err.value)
    for w in words:
        assert w in str(err.value)


def test_large_map_1024():
    rows = ['.' * 1024 for _ in range(1024)]
    rows[0] = 'G' + '.' * 1023
    rows[-1] = '.' * 1023 + 'S'
    (s,) = parse_scenarios(_one('\n'.join(rows), 'big'))
    assert s.grid.shape == (1024, 1024) and s.start == (1023, 1023)
    with pytest.raises(ScenarioError, match='1025x'):
        parse_scenarios(_one('\n'.join(rows + ['.' * 1024]), 'huge'))
