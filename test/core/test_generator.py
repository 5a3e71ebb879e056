# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The default data: six paradigms, 134 + 20 maps, seeded, solvable, as committed.

The random sets follow the fixed random-set rule (docs/paper-readings.md),
checked map by map by `random_rule_violations`, which must also catch maps
that break it.
"""

from collections import Counter
from pathlib import Path

from artplan_ros.core.generator import (generate_random_set, generate_stress_set,
                                        generate_training_set, main, PARADIGMS,
                                        random_rule_violations, random_set_seeds)
from artplan_ros.core.scenarios import load_scenarios
from artplan_ros.core.shortest import shortest_path_length
import numpy as np
import pytest

CONFIG = Path(__file__).resolve().parents[2] / 'config' / 'scenarios'


def test_training_set_shape_and_order():
    tr = generate_training_set()
    assert len(tr) == 134
    counts = Counter(s.paradigm for s in tr)
    assert set(counts) == set(PARADIGMS) and len(PARADIGMS) == 6
    # organised order: grouped by paradigm
    order = [s.paradigm for s in tr]
    groups = [p for i, p in enumerate(order) if i == 0 or order[i - 1] != p]
    assert groups == list(PARADIGMS)
    assert len({s.name for s in tr}) == 134


def test_every_default_map_solvable_and_blocking():
    for s in generate_training_set() + generate_stress_set():
        d = shortest_path_length(s.grid, s.start, s.goal)
        manhattan = abs(s.start[0] - s.goal[0]) + abs(s.start[1] - s.goal[1])
        assert d >= manhattan > 0, s.name
        assert not s.grid[s.start] and not s.grid[s.goal]
        assert s.grid[s.goal[0]:s.start[0] + 1, s.start[1]
                      ].any() or s.paradigm == 'culdesac', s.name


def test_seeded_and_varied():
    a, b = generate_random_set(5), generate_random_set(5)
    assert a == b
    assert generate_random_set(6) != a
    assert len(generate_random_set()) == 20
    tr = generate_training_set()
    for p in PARADIGMS:
        grids = {s.grid.tobytes() for s in tr if s.paradigm == p}
        assert len(grids) > 10, p   # varied in obstacle position and dimension


def test_committed_files_are_the_generator_output():
    assert load_scenarios(CONFIG / 'training.yaml') == generate_training_set()
    assert load_scenarios(CONFIG / 'random.yaml') == generate_random_set()
    assert load_scenarios(CONFIG / 'stress.yaml') == generate_stress_set()
    assert len(load_scenarios(CONFIG / 'smoke.yaml')) >= 3


# ---------------------------------------------------------------------------
# the random-set rule


def _boxes_of_the_draw(grid: np.ndarray) -> int:
    """Connect obstacle components (4-neighbour): a lower bound on the boxes behind a map."""
    from scipy.ndimage import label
    return int(label(grid)[1])


@pytest.mark.parametrize('seed', [2024, *range(40)])
def test_every_generated_map_follows_the_rule(seed):
    maps = generate_random_set(seed)
    assert len(maps) == 20
    for s in maps:
        assert random_rule_violations(s.grid, s.start, s.goal) == [], (seed, s.name)
        # the same properties, read off the map directly
        assert s.grid.shape == (20, 20)
        assert s.start[0] == 18 and s.goal[0] == 1
        assert abs(s.goal[1] - s.start[1]) <= 2
        assert not s.grid[s.start] and not s.grid[s.goal]
        rows = np.flatnonzero(s.grid.any(axis=1))
        assert rows.size and rows[0] >= 3 and rows[-1] <= 15
        assert 1 <= _boxes_of_the_draw(s.grid) <= 3
        c = s.start[1]
        assert s.grid[:, max(c - 3, 0):c + 4].any()
        assert shortest_path_length(s.grid, s.start, s.goal) > 0


def test_rule_varies_what_it_may_vary():
    maps = [s for seed in range(10) for s in generate_random_set(seed)]
    widths = set()
    for s in maps:
        cols = np.flatnonzero(s.grid.any(axis=0))
        widths.add(int(cols[-1] - cols[0] + 1))
    assert {abs(s.goal[1] - s.start[1]) for s in maps} == {0, 1, 2}
    assert len({s.start[1] for s in maps}) == 10            # columns 5..14
    assert min(widths) <= 3 and max(widths) >= 15           # single small box .. three spread ones
    counts = Counter(_boxes_of_the_draw(s.grid) for s in maps)
    assert set(counts) == {1, 2, 3}


def _open(start=(18, 10), goal=(1, 10)) -> tuple[np.ndarray, tuple, tuple]:
    g = np.zeros((20, 20), dtype=bool)
    g[10, 6:13] = True                                   # one legal box over the start column
    return g, start, goal


def test_checker_accepts_a_legal_hand_made_map():
    g, start, goal = _open()
    assert random_rule_violations(g, start, goal) == []
    g[3:6, 0:9] = True                                   # a 3 x 9 box: the largest allowed
    g[13:16, 11:20] = True
    assert random_rule_violations(g, start, goal) == []


def _violations(edit) -> list[str]:
    g, start, goal = _open()
    g, start, goal = edit(g, start, goal)
    return random_rule_violations(g, start, goal)


def _wide(g, s, t):
    g = np.zeros_like(g)
    g[8, 0:20] = True                                  # a full row: 3 legal boxes, but blocked
    return g, s, t


def _tall(g, s, t):
    g[3:8, 15] = True                                  # 5 high next to ...
    g[3:8, 17] = True  # ... another 5 high: 4+ boxes of height <= 3
    return g, s, t


@pytest.mark.parametrize('edit, words', [
    (lambda g, s, t: (g, s, (1, 13)), 'goal'),                       # 3 columns off
    (lambda g, s, t: (g, s, (2, 10)), 'goal'),                       # row 2
    (lambda g, s, t: (g, (17, 10), t), 'start'),                     # row 17
    (lambda g, s, t: (g, (18, 3), (1, 3)), 'start'),                 # column outside 5-14
    (lambda g, s, t: (np.pad(g, ((0, 1), (0, 0))), s, t), 'map is'),
    (lambda g, s, t: (g | _cell(g.shape, 16, 10), s, t), 'outside rows'),
    (lambda g, s, t: (g | _cell(g.shape, 2, 3), s, t), 'outside rows'),
    (lambda g, s, t: (g | _cells(g.shape, [(4, 0), (4, 19), (14, 0)]), s, t), 'boxes'),
    (_tall, 'boxes'),
    (lambda g, s, t: (_shift(g, 8), s, t), 'within 3 columns'),      # box moved to columns 14-19
    (lambda g, s, t: (np.zeros_like(g), s, t), 'no obstacle'),
    (_wide, 'not solvable'),
])
def test_checker_catches_a_broken_map(edit, words):
    v = _violations(edit)
    assert v and any(words in m for m in v), v


def _cell(shape, r, c):
    g = np.zeros(shape, dtype=bool)
    g[r, c] = True
    return g


def _cells(shape, cells):
    g = np.zeros(shape, dtype=bool)
    for r, c in cells:
        g[r, c] = True
    return g


def _shift(g, dc):
    out = np.zeros_like(g)
    out[:, dc:] = g[:, :g.shape[1] - dc]
    return out


def test_the_stress_set_breaks_the_rule():
    """Check that the first rule's maps (stress.yaml) are caught: no rubber stamp."""
    bad = [s.name for s in generate_stress_set()
           if random_rule_violations(s.grid, s.start, s.goal)]
    assert len(bad) >= 15


def test_random_sets_option_writes_k_files_by_the_seed_rule(tmp_path):
    assert random_set_seeds(3) == [1000, 1001, 1002]
    assert main(['--out', str(tmp_path), '--random-sets', '2']) == 0
    names = sorted(p.name for p in tmp_path.glob('*.yaml'))
    assert names == ['random-s1000.yaml', 'random-s1001.yaml', 'random.yaml', 'smoke.yaml',
                     'stress.yaml', 'training.yaml']
    a, b = (load_scenarios(tmp_path / f'random-s{s}.yaml') for s in (1000, 1001))
    assert a == generate_random_set(1000) and b == generate_random_set(1001) and a != b
    assert a != load_scenarios(tmp_path / 'random.yaml')
    # the default files are the committed ones, byte for byte
    for name in ('training.yaml', 'random.yaml', 'stress.yaml', 'smoke.yaml'):
        assert (tmp_path / name).read_bytes() == (CONFIG / name).read_bytes(), name
