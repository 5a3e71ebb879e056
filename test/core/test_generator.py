"""The default data: six paradigms, 134 + 20 maps, seeded, solvable, as committed."""

from collections import Counter
from pathlib import Path

from artplan_ros.core.generator import (PARADIGMS, generate_random_set, generate_training_set)
from artplan_ros.core.scenarios import load_scenarios
from artplan_ros.core.shortest import shortest_path_length

CONFIG = Path(__file__).resolve().parents[2] / "config" / "scenarios"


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
    for s in generate_training_set() + generate_random_set():
        d = shortest_path_length(s.grid, s.start, s.goal)
        manhattan = abs(s.start[0] - s.goal[0]) + abs(s.start[1] - s.goal[1])
        assert d >= manhattan > 0, s.name
        assert not s.grid[s.start] and not s.grid[s.goal]
        assert s.grid[s.goal[0]:s.start[0] + 1, s.start[1]].any() or s.paradigm == "culdesac", s.name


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
    assert load_scenarios(CONFIG / "training.yaml") == generate_training_set()
    assert load_scenarios(CONFIG / "random.yaml") == generate_random_set()
    assert len(load_scenarios(CONFIG / "smoke.yaml")) >= 3
