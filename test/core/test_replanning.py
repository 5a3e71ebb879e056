# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Goal-directed replanning (Planner._replan_move): every way it follows is a shortest one.

Each replanning step of whole episodes is checked against a plain breadth-first search
on the robot's memory at that moment (unknown cells free, known blocked cells avoided,
unbounded grid cut to a generous box): the way from the robot has exactly the shortest
length, every step of it is to a 4-neighbour not known blocked, and the move issued
follows its first straight segment. The search's learnt h (Adaptive A*, kept from one
search to the next) stays a lower bound of every cell's distance to the goal.
"""

from __future__ import annotations

from collections import deque
import random

from artplan_ros.core import jit
from artplan_ros.core import planner as planner_mod
from artplan_ros.core.planner import Planner
from artplan_ros.core.vision import VisionSensor
from artplan_ros.core.workspace import WorkSpace
from bench.path_quality import make_layout
import pytest


def bfs_distance(start, goal, blocked, margin=40):
    """Shortest 4-connected distance avoiding `blocked` (None if none within the box)."""
    rows = [c[0] for c in blocked] + [start[0], goal[0]]
    cols = [c[1] for c in blocked] + [start[1], goal[1]]
    r0, r1, c0, c1 = min(rows) - margin, max(rows) + margin, min(cols) - margin, max(cols) + margin
    dist = {start: 0}
    q = deque([start])
    while q:
        cur = q.popleft()
        if cur == goal:
            return dist[cur]
        r, c = cur
        for nb in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if nb not in dist and nb not in blocked and r0 <= nb[0] <= r1 and c0 <= nb[1] <= c1:
                dist[nb] = dist[cur] + 1
                q.append(nb)
    return None


def bfs_field(goal, blocked, margin=40):
    """Return the steps from every cell of a generous box to the goal, avoiding `blocked`."""
    rows = [c[0] for c in blocked] + [goal[0]]
    cols = [c[1] for c in blocked] + [goal[1]]
    r0, r1, c0, c1 = min(rows) - margin, max(rows) + margin, min(cols) - margin, max(cols) + margin
    dist = {goal: 0}
    q = deque([goal])
    while q:
        cur = q.popleft()
        r, c = cur
        for nb in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if nb not in dist and nb not in blocked and r0 <= nb[0] <= r1 and c0 <= nb[1] <= c1:
                dist[nb] = dist[cur] + 1
                q.append(nb)
    return dist


def run_checked(scenario, seed, monkeypatch, compiled=False):
    """Run one episode, checking every replanning step; `compiled`: core.replan's search."""
    if compiled:
        jit.load_kernels()
    checked = []
    original = Planner._replan_move

    def checking(self, reading):
        move = original(self, reading)
        want = bfs_distance(self.pos, self.goal, self.known_blocked)
        if move is None:
            assert want is None
            return move
        way = self.replan_way()[0]
        cells, cur = [self.pos], self.pos
        while way[cur] is not None:
            nxt = way[cur]
            assert abs(nxt[0] - cur[0]) + abs(nxt[1] - cur[1]) == 1
            assert nxt not in self.known_blocked
            cells.append(nxt)
            cur = nxt
        assert cur == self.goal and len(cells) - 1 == want       # a shortest way
        dr, dc = move.direction.delta
        assert cells[1] == (self.pos[0] + dr, self.pos[1] + dc)  # the move follows it
        assert all(cells[k] == (self.pos[0] + dr * k, self.pos[1] + dc * k)
                   for k in range(1, move.distance + 1))
        if len(checked) % 4 == 0:               # the learnt h is admissible (every 4th step)
            field = bfs_field(self.goal, self.known_blocked)
            learnt = self.learnt_h()
            assert learnt and all(h <= field[c] for c, h in learnt.items() if c in field)
        checked.append(want)
        return move

    monkeypatch.setattr(Planner, '_replan_move', checking)
    planner = Planner(seed=seed, compile_replanning=compiled)
    vision, world = VisionSensor(), WorkSpace(scenario)
    planner.begin_episode(scenario.start, scenario.goal)
    assert planner._compiled == compiled
    reading = vision.sense(scenario.grid, scenario.start)
    while (move := planner.decide(reading)) is not None:
        outcome = world.apply(move)
        planner.observe(outcome)
        reading = vision.sense(scenario.grid, outcome.position)
    summary, _ = planner.finish()
    return summary, checked


@pytest.mark.parametrize('compiled', [False, True])
@pytest.mark.parametrize('n', [60, 128])
def test_every_replanned_way_is_a_shortest_one(n, compiled, monkeypatch):
    steps = 0
    for seed in range(4):
        scenario = make_layout(n, random.Random(seed * 7 + n)).scenario('w')
        summary, checked = run_checked(scenario, seed, monkeypatch, compiled)
        assert summary.reached_goal
        steps += len(checked)
    assert steps >= 10                  # the worlds do make the planner replan


def test_a_wrong_tail_distance_is_caught(monkeypatch):
    """
    Check that a wrong tail distance is caught.

    Sanity: a search that trusts a too-long distance on the reused part of the old way
    (its stored steps, and the search's h there, + 2 at each rebuild) gives ways longer
    than the shortest, and the check above fails.
    """
    real = planner_mod._link_way

    def skewed(pos, end, g_of, closed, head, way, rest, learnt):
        cur = end
        while way.get(cur) is not None:          # the kept part, the goal itself excepted
            rest[cur] += 2
            learnt[cur] = rest[cur]
            cur = way[cur]
        return real(pos, end, g_of, closed, head, way, rest, learnt)

    monkeypatch.setattr(planner_mod, '_link_way', skewed)
    failed = False
    for seed in range(4):
        scenario = make_layout(128, random.Random(seed * 7 + 128)).scenario('w')
        try:
            run_checked(scenario, seed, monkeypatch)
        except AssertionError:
            failed = True
            break
    assert failed


def test_an_inadmissible_learnt_h_is_caught(monkeypatch):
    """Sanity: learnt h values one too high (C* - g + 1) fail the checks above."""
    real = planner_mod._a_star

    def too_high(pos, tail, blocked, inside, goal, learnt=None):
        found = real(pos, tail, blocked, inside, goal, learnt)
        for cell in learnt:
            if cell not in tail:
                learnt[cell] += 1
        return found

    monkeypatch.setattr(planner_mod, '_a_star', too_high)
    with pytest.raises(AssertionError):
        for seed in range(4):
            scenario = make_layout(128, random.Random(seed * 7 + 128)).scenario('w')
            run_checked(scenario, seed, monkeypatch)
