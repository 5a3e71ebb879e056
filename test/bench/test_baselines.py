# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The benchmark baselines are correct (no timing here): Bug2 and LRTA*."""

from __future__ import annotations

import random

from artplan_ros.core.scenarios import scenario_from_text
from bench.baselines.bug2 import bug2, ContactSensor, m_line
from bench.baselines.lrta import LRTAStar, run_until_converged
from bench.path_quality import make_world, shortest
import numpy as np
import pytest


def world(rows):
    s = scenario_from_text('t', '\n'.join(rows))
    return s.grid, s.start, s.goal


def valid_path(grid, path, start, goal):
    assert path[0] == start and path[-1] == goal
    for a, b in zip(path, path[1:]):
        assert abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1
        assert not grid[b]


def test_m_line_is_4_connected_and_ends_at_goal():
    for goal in [(0, 5), (0, 9), (3, 0), (7, 2), (2, 2)]:
        line = m_line((7, 5), goal)
        assert line[0] == (7, 5) and line[-1] == goal
        assert all(abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1 for a, b in zip(line, line[1:]))
        assert len(line) == abs(7 - goal[0]) + abs(5 - goal[1]) + 1


def test_contact_sensor_is_relative_to_heading():
    g, _, _ = world(['..G..', '.....', '.#...', '.S...', '.....'])
    s = ContactSensor(g)
    assert s.read((3, 1), 0) == (True, False, False)      # heading north: wall in front
    assert s.read((3, 1), 1) == (False, True, False)      # heading east: wall on the left
    assert s.read((3, 1), 3) == (False, False, True)      # heading west: wall on the right
    assert s.blocked((0, 0), 0) and s.blocked((0, 0), 3)  # map edge counts as obstacle


@pytest.mark.parametrize('rows', [
    ['...G...', '.......', '..###..', '.......', '...S...'],                       # wall
    ['....G....', '.........', '..#####..', '..#...#..', '..#.S.#..', '.........'],  # cup
    ['.G.....', '.......', '####.##', '.......', '..S....'],                       # gap
    ['...G....', '........', '...####.', '........', '#####...', '........',
     '...S....'],                                                                  # staggered
    ['G......', '.......', '.######', '.......', '######.', '.......', 'S......'],  # zigzag
    # a bar inside a cup, one cell below its bottom: the leave point on the M-line between
    # them is blocked ahead (a new hit point there, not a way back to the first one)
    ['.....G.....', '...........', '..#######..', '..#.....#..', '..#.###.#..',
     '..#.....#..', '...........', '.....S.....'],
])
def test_bug2_reaches_the_goal_on_solvable_worlds(rows):
    g, start, goal = world(rows)
    res = bug2(g, start, goal)
    assert res.reached_goal, res.stop_reason
    valid_path(g, res.path, start, goal)
    assert res.path_length >= shortest(g, start, goal)
    assert res.collisions == 0


def test_bug2_goes_straight_when_nothing_blocks():
    g, start, goal = world(['..G..', '.....', '.....', '.....', '..S..'])
    res = bug2(g, start, goal)
    assert res.reached_goal and res.path_length == 4


def test_bug2_reports_an_unreachable_goal():
    g, start, goal = world(['.......', '..###..', '..#G#..', '..###..', '.......', '...S...'])
    res = bug2(g, start, goal)
    assert not res.reached_goal
    assert res.stop_reason == 'returned to hit point'


def test_bug2_solves_the_benchmark_worlds():
    for size in (30, 60):
        for seed in range(6):
            s = make_world(size, random.Random(seed))
            res = bug2(s.grid, s.start, s.goal)
            assert res.reached_goal, (size, seed, res.stop_reason)
            valid_path(s.grid, res.path, s.start, s.goal)


def test_every_method_is_at_least_as_long_as_the_shortest_path():
    """No path that reached the goal is shorter than the BFS yardstick (nor does Bug2 fail)."""
    from bench.path_quality import family, make_layout, run_bug2, run_lrta
    for size in (30, 60):
        rng = random.Random(5 * 1000 + size)          # bench.path_quality --seed 5's worlds
        for i in range(3):
            scenarios = family(make_layout(size, rng), 'moved', 3, random.Random(i))
            for fn in (run_bug2, run_lrta):
                for ep in fn(scenarios, i):
                    assert ep.length >= ep.shortest > 0, (fn.__name__, size, i)
            assert all(ep.reached for ep in run_bug2(scenarios, i)), (size, i)


def test_lrta_single_trial_reaches_goal_and_learns():
    g, start, goal = world(['....G....', '.........', '..#####..', '..#...#..', '..#.S.#..',
                            '.........'])
    agent = LRTAStar(goal, seed=1)
    t = agent.trial(g, start)
    assert t.reached_goal
    valid_path(g, t.path, start, goal)
    assert t.updates > 0                    # the cup raises h inside it


@pytest.mark.parametrize('seed', range(4))
def test_lrta_converges_to_the_shortest_path(seed):
    g, start, goal = world(['....G....', '.........', '..#####..', '..#...#..', '..#.S.#..',
                            '.........', '.........'])
    trials, k = run_until_converged(g, start, goal, max_trials=300, seed=seed)
    assert k is not None
    assert trials[-1].path_length == shortest(g, start, goal)
    assert trials[0].path_length >= trials[-1].path_length


def test_lrta_converges_on_a_small_benchmark_world():
    rng = random.Random(3)
    s = make_world(30, rng)
    trials, k = run_until_converged(s.grid, s.start, s.goal, max_trials=1000, seed=0)
    assert k is not None
    assert trials[-1].path_length == shortest(s.grid, s.start, s.goal)


def test_lrta_h_stays_admissible():
    g, start, goal = world(['G......', '.......', '.######', '.......', '######.', '.......',
                            'S......'])
    from artplan_ros.core.shortest import bfs_distances
    dist = bfs_distances(~np.asarray(g, dtype=bool), goal)
    agent = LRTAStar(goal, seed=0)
    for _ in range(5):
        agent.trial(g, start)
    assert all(v <= dist[c] for c, v in agent.h.items())


def test_a_path_shorter_than_the_shortest_is_refused():
    from bench.path_quality import Episode
    Episode(True, 6, 6, 6, 0, (), ())                  # as long as the shortest: fine
    Episode(False, 3, 6, 3, 0, (), ())                 # not reached: no ratio, no check
    with pytest.raises(ValueError, match='shorter than the shortest'):
        Episode(True, 5, 6, 5, 0, (), ())
