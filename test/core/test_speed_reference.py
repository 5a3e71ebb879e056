# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The planner's fast bookkeeping gives exactly the episodes of the straightforward code.

The planner's speed functions (issue 16, big maps) are checked against the plain
versions they replaced, kept here as the reference: `_known_ahead` and
`_obstacle_row_ahead` scanning every row to the goal row, `forward_first_path` and
`moves_from_cells` as first written, replanning with its way rebuilt and copied whole
(`_replan_move`, `_a_star_field`, `_straight_way` of main at 6f5a437), a work space
that turns the whole map into lists up front and moves one `is_free` call per cell, the
shortcut search run at every step (no `_shortcut_ahead` pre-check, issue 17), the sensor's
four runs one by one, and the memory's and the reward's bookkeeping of every step
(`_remember`, `observe`, `immediate_reward`) one cell and one call at a time. The same
episodes (tabula rasa worlds of 20x20 to 256x256, and families of five encounters that
recall, correct and replay plans) run once with the package's code and once with the
references swapped in: every episode's moves, summary and stored plan must be the same. A
deliberately wrong fast function is caught.

Replanning is the exception: its search is incremental (Adaptive A*, its h learnt from
one search to the next), so where several ways are equally short it may take another
one than the reference's plain A*, and the episode goes on differently from there. What
must stay equal is compared instead: at every replanning step of the same episodes, the
way's length equals the reference search's, from scratch, on the same memory (and
test_replanning.py checks each way against a breadth-first search); the goal is reached
in the same episodes with either replanning.
"""

from __future__ import annotations

from collections import deque
from heapq import heappop, heappush
import random

from artplan_ros.core import planner as planner_mod
from artplan_ros.core import plans as plans_mod
from artplan_ros.core import vision as vision_mod
from artplan_ros.core.engine import run_episode
from artplan_ros.core.experience import Experience
from artplan_ros.core.planner import Planner
from artplan_ros.core.types import Direction, Move, MoveOutcome
from artplan_ros.core.vision import VisionSensor
from artplan_ros.core.workspace import WorkSpace
from bench.path_quality import family, graph_params, make_layout
import pytest

_STEP = {Direction.FORWARD: (-1, 0), Direction.BACKWARD: (1, 0),
         Direction.LEFT: (0, -1), Direction.RIGHT: (0, 1)}


# --- the references: the straightforward code the fast versions replaced -------------------
def ref_known_ahead(self, col):
    r, gr = self.pos[0], self.goal[0]
    return any((rr, col) in self.known_blocked for rr in range(gr, r))


def ref_obstacle_row_ahead(self):
    r, c = self.pos
    for rr in range(r - 1, self.goal[0] - 1, -1):
        if (rr, c) in self.known_blocked:
            return rr
    return r - 1


def ref_moves_from_cells(cells):
    out = []
    for (r0, c0), (r1, c1) in zip(cells, cells[1:]):
        d = next(k for k, v in _STEP.items() if v == (r1 - r0, c1 - c0))
        if out and out[-1].direction == d:
            out[-1] = Move(d, out[-1].distance + 1)
        else:
            out.append(Move(d, 1))
    return out


def ref_forward_first_path(free, start, goal):
    if start not in free or goal not in free:
        return None
    dist = {goal: 0}
    q = deque([goal])
    while q and start not in dist:
        cur = q.popleft()
        k = dist[cur] + 1
        for dr, dc in _STEP.values():
            nb = (cur[0] + dr, cur[1] + dc)
            if nb in free and nb not in dist:
                dist[nb] = k
                q.append(nb)
    if start not in dist:
        return None
    path, cur, last = [start], start, None
    order = list(_STEP.values())
    while cur != goal:
        want = dist[cur] - 1
        prefs = [_STEP[Direction.FORWARD]] + ([last] if last else []) + order
        for step in prefs:
            nb = (cur[0] + step[0], cur[1] + step[1])
            if dist.get(nb) == want:
                cur, last = nb, step
                break
        path.append(cur)
    return path


def ref_replan_move(self, reading):
    blocked = self.known_blocked
    pos, goal = self.pos, self.goal
    cache = self._field
    tail, old_way = {goal: 0}, None
    if cache is not None and cache[0] != len(blocked) and pos in cache[1]:
        if cache[1].keys().isdisjoint(blocked):
            cache = self._field = (len(blocked), cache[1], cache[2])
        else:
            old_way, rest, cur = cache[1], cache[2], pos
            while cur is not None:
                if cur in blocked:
                    tail = {}
                else:
                    tail[cur] = rest[cur]
                cur = old_way[cur]
            tail.pop(pos, None)
            cache = self._field = None
    if cache is None or cache[0] != len(blocked) or pos not in cache[1]:
        ends = (goal, pos, self.start)
        rows = [x[0] for x in ends]
        cols = [x[1] for x in ends]
        if blocked:
            rows += [min(blocked)[0], max(blocked)[0]]
            cols += [min(c[1] for c in blocked), max(c[1] for c in blocked)]
        box = (min(rows) - 1, max(rows) + 1, min(cols) - 1, max(cols) + 1)
        way, rest = ref_a_star_field(pos, tail, blocked, box, goal, old_way)
        cache = self._field = (len(blocked), way, rest)
    nxt_of = cache[1]
    if pos not in nxt_of or nxt_of[pos] is None:
        return None
    nxt = nxt_of[pos]
    step = (nxt[0] - pos[0], nxt[1] - pos[1])
    d = next(k for k, v in _STEP.items() if v == step)
    limit = reading.free(d)
    n, cur = 0, pos
    while n < limit:
        ahead = nxt_of.get(cur)
        if ahead is None or (ahead[0] - cur[0], ahead[1] - cur[1]) != step:
            break
        cur, n = ahead, n + 1
    self.pending = 'replan'
    return Move(d, max(1, n))


def ref_a_star_field(pos, tail, blocked, box, goal, old_way):
    gr, gc = goal
    r0, r1, c0, c1 = box
    g_of = {pos: 0}
    closed = set()
    heap = [(tail.get(pos, abs(pos[0] - gr) + abs(pos[1] - gc)), 0, 0, pos)]
    seq = 0
    while heap:
        _, neg_g, _, cur = heappop(heap)
        if cur in closed:
            continue
        closed.add(cur)
        if cur in tail:
            return ref_straight_way(cur, pos, g_of, closed, tail, old_way)
        g = 1 - neg_g
        cr, cc = cur
        for nb in ((cr, cc - 1), (cr, cc + 1), (cr - 1, cc), (cr + 1, cc)):
            nr, nc = nb
            if (r0 <= nr <= r1 and c0 <= nc <= c1 and nb not in closed and nb not in blocked
                    and g < g_of.get(nb, g + 1)):
                g_of[nb] = g
                seq += 1
                h = tail.get(nb)
                heappush(heap, (g + (abs(nr - gr) + abs(nc - gc) if h is None else h),
                                -g, seq, nb))
    return {}, {}


def ref_straight_way(end, pos, g_of, closed, tail, old_way):
    way, rest = {}, {}
    cur = end
    while cur is not None:
        way[cur] = old_way[cur] if old_way is not None and cur in old_way else None
        rest[cur] = tail[cur]
        if way[cur] is None:
            break
        cur = way[cur]
    cur, step = end, None
    while cur != pos:
        want = g_of[cur] - 1
        cr, cc = cur
        options = ((cr - 1, cc), (cr + 1, cc), (cr, cc - 1), (cr, cc + 1))
        if step is not None:
            options = ((cr + step[0], cc + step[1]),) + options
        for nb in options:
            if nb in closed and g_of[nb] == want:
                break
        step = (nb[0] - cr, nb[1] - cc)
        way[nb] = cur
        rest[nb] = rest[cur] + 1
        cur = nb
    return way, rest


def ref_is_free(self, cell):
    if not hasattr(self, 'ref_cells'):
        self.ref_cells = self.grid.tolist()              # the whole map, up front
    r, c = cell
    return 0 <= r < self.rows and 0 <= c < self.cols and not self.ref_cells[r][c]


def ref_apply(self, move):
    dr, dc = _STEP[move.direction]                       # one is_free call per cell
    r, c = self.position
    moved = 0
    while moved < move.distance and self.is_free((r + dr, c + dc)):
        r, c = r + dr, c + dc
        moved += 1
    collision = moved < move.distance
    self.position = (r, c)
    self.path_length += moved
    self.collisions += int(collision)
    return MoveOutcome(move=move, moved=moved, collision=collision,
                       position=self.position, reached_goal=self.position == self.goal)


def ref_remember(self, reading):
    r, c = self.pos                                      # one add per cell
    free, blocked, far = self.known_free, self.known_blocked, reading.far_range
    free.add(self.pos)
    for (dr, dc), f in (((-1, 0), reading.free_front), ((1, 0), reading.free_back),
                        ((0, -1), reading.free_left), ((0, 1), reading.free_right)):
        for k in range(1, f + 1):
            free.add((r + dr * k, c + dc * k))
        if f < far:
            blocked.add((r + dr * (f + 1), c + dc * (f + 1)))


def ref_observe(self, outcome):
    before = self.pos                                    # the cells moved over, one by one
    self.pos = tuple(outcome.position)
    dr, dc = _STEP[outcome.move.direction]
    for k in range(1, outcome.moved + 1):
        self.known_free.add((before[0] + dr * k, before[1] + dc * k))
        self.walked.add((before[0] + dr * k, before[1] + dc * k))
    if outcome.collision:
        self.collisions += 1
        self.known_blocked.add((self.pos[0] + dr, self.pos[1] + dc))
    self.path_length += outcome.moved
    self.rewards.append(planner_mod.immediate_reward(before, outcome, self.goal))
    self.distances.append(max(outcome.moved, 1))
    if self.pending == 'plan' and self.queue:
        self.queue[0][2] += outcome.moved
        self.used_plan = True
    if self.pending in ('explore', 'return', 'shortcut', 'pocket'):
        self.used_plan = True
    self.strategy.observe(outcome)
    self.pending = None


def ref_immediate_reward(before, outcome, goal):
    def manhattan(a, b):
        return abs(a[0] - b[0]) + abs(a[1] - b[1])
    if outcome.collision:
        return -1.0 if outcome.moved == 0 else -0.5
    if outcome.reached_goal or manhattan(outcome.position, goal) < manhattan(before, goal):
        return 1.0
    return 0.5


def ref_shortcut_ahead(self):
    return True                                          # always search for a shortcut


def ref_free_runs(grid, pos, limit):
    out = []
    for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):   # front, back, left, right
        r, c = pos
        count = 0
        while count < limit:
            r, c = r + dr, c + dc
            if not (0 <= r < len(grid) and 0 <= c < len(grid[0])) or grid[r][c]:
                break
            count += 1
        out.append(count)
    return tuple(out)


REFERENCES = [(Planner, '_known_ahead', ref_known_ahead),
              (Planner, '_shortcut_ahead', ref_shortcut_ahead),
              (vision_mod, 'free_runs', ref_free_runs),
              (Planner, '_obstacle_row_ahead', ref_obstacle_row_ahead),
              (plans_mod, 'forward_first_path', ref_forward_first_path),
              (plans_mod, 'moves_from_cells', ref_moves_from_cells),
              (WorkSpace, 'is_free', ref_is_free),
              (WorkSpace, 'apply', ref_apply),
              (Planner, '_remember', ref_remember),
              (Planner, 'observe', ref_observe),
              (planner_mod, 'immediate_reward', ref_immediate_reward)]


# --- the episodes ----------------------------------------------------------------------------
def worlds():
    """(name, encounters, planner overrides): tabula rasa worlds and five-encounter families."""
    out = [(f'scaling {n}', [make_layout(n, random.Random(n)).scenario(f's{n}')], {})
           for n in (20, 64, 128, 256)]                 # bench.scaling's worlds
    for n in (30, 60, 128):
        for seed in range(3):
            lay = make_layout(n, random.Random(1000 * n + seed))
            for kind in ('identical', 'shifted', 'moved'):
                out.append((f'{n} {seed} {kind}', family(lay, kind, 5, random.Random(seed)), {}))
    lay = make_layout(60, random.Random(7))
    out.append(('60 replay', family(lay, 'shifted', 4, random.Random(7)),
                {'length_learning': False, 'memory': False}))
    return out


def run_all():
    """Every world's episodes: (moves, summary fields, stored plans) per encounter."""
    p = graph_params()
    out = {}
    for name, scenarios, overrides in worlds():
        planner = Planner(seed=len(name), **{**p.get('planner', {}), **overrides})
        experience = Experience(**p.get('recognizer', {}))
        vision = VisionSensor(**p.get('vision', {}))
        episodes = []
        for i, s in enumerate(scenarios):
            r = run_episode(s, planner, experience, vision, index=i)
            episodes.append((tuple(planner.trace), r.path_length, r.reached_goal,
                             r.stop_reason, r.used_plan, r.searched, r.total_reward,
                             repr(r.extra), experience.library.to_state()))
        out[name] = episodes
    return out


@pytest.fixture(scope='module')
def fast_episodes():
    return run_all()


def with_references(monkeypatch, calls=None):
    for owner, name, ref in REFERENCES:
        if calls is not None:
            def counted(*a, _ref=ref, _name=name):
                calls[_name] = calls.get(_name, 0) + 1
                return _ref(*a)
            monkeypatch.setattr(owner, name, counted)
        else:
            monkeypatch.setattr(owner, name, ref)


def test_fast_code_gives_the_reference_episodes(fast_episodes, monkeypatch):
    calls = {}
    with monkeypatch.context() as m:
        with_references(m, calls)
        reference = run_all()
    for _, name, _ in REFERENCES:           # every reference ran, so every fast one was compared
        assert calls.get(name, 0) > 0, name
    assert calls['forward_first_path'] >= 50
    assert reference.keys() == fast_episodes.keys()
    for name in reference:
        assert fast_episodes[name] == reference[name], name
    moves = sum(len(e[0]) for eps in reference.values() for e in eps)
    assert moves > 3000


def ref_way_length(planner):
    """
    Return the reference search's way length from the robot on its memory (None: no way).

    Its memory: the cells the replanning takes as blocked, those sensed and any recalled
    from the class (`replan_memory`).
    """
    blocked, pos, goal = planner.replanning_blocked(), planner.pos, planner.goal
    ends = (goal, pos, planner.start)
    rows = [x[0] for x in ends] + [c[0] for c in blocked]
    cols = [x[1] for x in ends] + [c[1] for c in blocked]
    box = (min(rows) - 1, max(rows) + 1, min(cols) - 1, max(cols) + 1)
    way, rest = ref_a_star_field(pos, {goal: 0}, blocked, box, goal, None)
    return rest.get(pos)


def replan_lengths(monkeypatch, replan):
    """Run every world with `replan` as the replanning; (way length, reference's) per step."""
    pairs = []

    def checked(self, reading):
        move = replan(self, reading)
        if move is not None:
            pairs.append((self._field[2].get(self.pos), ref_way_length(self)))
        return move

    monkeypatch.setattr(Planner, '_replan_move', checked)
    return run_all(), pairs


def test_replanning_keeps_the_reference_lengths(fast_episodes, monkeypatch):
    with monkeypatch.context() as m:
        episodes, pairs = replan_lengths(m, _REAL_REPLAN)
    assert len(pairs) >= 100
    assert all(a == b for a, b in pairs)
    with monkeypatch.context() as m:
        m.setattr(Planner, '_replan_move', ref_replan_move)
        reference = run_all()
    assert reference.keys() == fast_episodes.keys()
    for name in reference:
        assert [e[2] for e in fast_episodes[name]] == [e[2] for e in reference[name]], name


def test_a_replanning_longer_than_the_reference_is_caught(monkeypatch):
    with monkeypatch.context() as m:
        _, pairs = replan_lengths(m, _stale_replan)
    assert any(a != b for a, b in pairs)


@pytest.mark.parametrize('owner, name, wrong', [
    # off by one: an obstacle in the row just ahead of the robot does not count
    (Planner, '_known_ahead',
     lambda self, col: any((rr, col) in self.known_blocked
                           for rr in range(self.goal[0], self.pos[0] - 1))),
    # the last step first instead of forward first
    (plans_mod, '_PREFS', {k: v[1:] + v[:1] if k else v for k, v in plans_mod._PREFS.items()}),
    # a replanning way kept although a new obstacle lies on it
    (Planner, '_replan_move', lambda self, reading: _stale_replan(self, reading)),
    # a shortcut two cells shorter than the plan taken for none
    (Planner, '_shortcut_ahead', lambda self: _shortcut_ahead_wanting(self, slack=3)),
    # the sensor's far loop one cell short toward the back
    (vision_mod, 'free_runs', lambda grid, pos, limit: _short_back(grid, pos, limit)),
])
def test_a_wrong_fast_function_is_caught(fast_episodes, monkeypatch, owner, name, wrong):
    monkeypatch.setattr(owner, name, wrong)
    assert run_all() != fast_episodes


_REAL_REPLAN = Planner._replan_move


def _stale_replan(self, reading):
    """Replanning that never looks at obstacles learnt while it follows its way."""
    if self._field is not None and self.pos in self._field[1]:
        self._field = (len(self.known_blocked),) + self._field[1:]
    return _REAL_REPLAN(self, reading)


def _shortcut_ahead_wanting(self, slack):
    """_shortcut_ahead that wants a plan point `slack` (not 2) cells longer than straight."""
    r0, c0 = self.pos
    cells = self._plan_ahead()
    return any(k - abs(r - r0) - abs(c - c0) >= slack and (r, c) in self.known_free
               and (r, c) not in self.known_blocked for (r, c), (k, _, _) in cells.items())


_REAL_FREE_RUNS = vision_mod.free_runs


def _short_back(grid, pos, limit):
    f, b, left, right = _REAL_FREE_RUNS(grid, pos, limit)
    return f, max(0, b - 1), left, right
