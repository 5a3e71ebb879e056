# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Action plans Pl(lm(d), rm(d), fm(d), bm(d)), eq. 1 (U_j), eq. 2 (c(d)) and the plan library."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import heapq
from typing import Iterable, Sequence

from .reward import APPROACH, AVOID, manhattan
from .types import Direction, Move

_STEP = {Direction.FORWARD: (-1, 0), Direction.BACKWARD: (1, 0),
         Direction.LEFT: (0, -1), Direction.RIGHT: (0, 1)}
_BY_STEP = {v: k for k, v in _STEP.items()}
_STEPS = tuple(_STEP.values())


@dataclass(frozen=True)
class ActionPlan:
    """The ordered moves that led to the goal for one structure class, with U_j (eq. 1)."""

    moves: tuple[Move, ...]
    total_reward: float
    class_id: int = -1
    scenario: str = ''
    uses: int = 0

    @property
    def path_length(self) -> int:
        return sum(m.distance for m in self.moves)

    def __str__(self) -> str:
        return ' '.join(str(m) for m in self.moves)

    def to_dict(self) -> dict:
        return {'moves': [[int(m.direction), m.distance] for m in self.moves],
                'total_reward': float(self.total_reward), 'class_id': int(self.class_id),
                'scenario': self.scenario, 'uses': int(self.uses)}

    @classmethod
    def from_dict(cls, d: dict) -> 'ActionPlan':
        return cls(moves=tuple(Move(Direction(int(a)), int(b)) for a, b in d['moves']),
                   total_reward=float(d['total_reward']), class_id=int(d.get('class_id', -1)),
                   scenario=str(d.get('scenario', '')), uses=int(d.get('uses', 0)))


def correct_distance(d: int, d_next: int, delta: int = 1) -> int:
    """c(d), eq. 2: d(t+1) > d => d + Delta; d(t+1) < d => d - Delta (never below 1)."""
    if d_next > d:
        return d + delta
    if d_next < d:
        return max(1, d - delta)
    return d


def total_reward(distances: Iterable[float], rewards: Iterable[float]) -> float:
    """U_j = sum_i c(d)_i * r(s, a)_i, eq. 1."""
    return float(sum(d * r for d, r in zip(distances, rewards)))


def moves_from_cells(cells: Sequence[tuple[int, int]]) -> list[Move]:
    """Run-length code a 4-connected cell path into moves."""
    out: list[Move] = []
    last, run = None, 0
    for (r0, c0), (r1, c1) in zip(cells, cells[1:]):
        d = _BY_STEP.get((r1 - r0, c1 - c0))
        if d is None:
            raise ValueError(f'cells {(r0, c0)} and {(r1, c1)} are not 4-neighbours')
        if d is last:
            run += 1
            continue
        if last is not None:
            out.append(Move(last, run))
        last, run = d, 1
    if last is not None:
        out.append(Move(last, run))
    return out


def plan_rewards(
    start: tuple[int, int], goal: tuple[int, int], moves: Sequence[Move]
) -> list[float]:
    """r(s, a) of each plan move when followed freely: approach (+1) or avoidance detour (+0.5)."""
    pos, out = start, []
    for m in moves:
        dr, dc = _STEP[m.direction]
        nxt = (pos[0] + dr * m.distance, pos[1] + dc * m.distance)
        out.append(APPROACH if manhattan(nxt, goal) < manhattan(pos, goal) else AVOID)
        pos = nxt
    return out


def fewest_turn_path(
    free: set, start: tuple[int, int], goal: tuple[int, int]
) -> list[tuple[int, int]] | None:
    """Shortest 4-connected path over the cells in `free`; among shortest, fewest turns."""
    if start not in free or goal not in free:
        return None
    big = 1000  # a cell costs more than any number of turns on these maps
    dist: dict = {}
    prev: dict = {}
    heap = [(0, start, -1)]
    dist[(start, -1)] = 0
    while heap:
        cost, cell, d = heapq.heappop(heap)
        if dist.get((cell, d), None) != cost:
            continue
        if cell == goal:
            path = [cell]
            key = (cell, d)
            while key in prev:
                key = prev[key]
                path.append(key[0])
            return path[::-1]
        for nd, (dr, dc) in enumerate(_STEP.values()):
            nxt = (cell[0] + dr, cell[1] + dc)
            if nxt not in free:
                continue
            nc = cost + big + (1 if d not in (-1, nd) else 0)
            if nc < dist.get((nxt, nd), 1 << 60):
                dist[(nxt, nd)] = nc
                prev[(nxt, nd)] = (cell, d)
                heapq.heappush(heap, (nc, nxt, nd))
    return None


def forward_first_path(free: set, start: tuple[int, int],
                       goal: tuple[int, int]) -> list[tuple[int, int]] | None:
    """
    Return a shortest 4-connected path that goes forward first.

    Shortest 4-connected path over the cells in `free`; among shortest, the one that
    goes forward whenever it can, else keeps its direction: its turns lie where the
    robot met an obstacle (so the sensor can time them when the plan is reused).
    """
    if start not in free or goal not in free:
        return None
    dist = {goal: 0}
    unseen = set(free)                      # the free cells without a distance yet
    unseen.discard(goal)
    take = unseen.remove
    layer, k = [goal], 0
    while layer and start in unseen:        # breadth first, one distance layer at a time
        k += 1
        nxt = []
        add = nxt.append
        for r, c in layer:                  # the four neighbours unrolled: the hot loop of
            nb = (r - 1, c)                 # plan synthesis (one test per neighbour, no
            if nb in unseen:                # tuple of neighbours built per cell)
                take(nb)
                dist[nb] = k
                add(nb)
            nb = (r + 1, c)
            if nb in unseen:
                take(nb)
                dist[nb] = k
                add(nb)
            nb = (r, c - 1)
            if nb in unseen:
                take(nb)
                dist[nb] = k
                add(nb)
            nb = (r, c + 1)
            if nb in unseen:
                take(nb)
                dist[nb] = k
                add(nb)
        layer = nxt
    if start not in dist:
        return None
    path, cur, last = [start], start, None
    for want in range(dist[start] - 1, -1, -1):
        for step in _PREFS[last]:
            nb = (cur[0] + step[0], cur[1] + step[1])
            if dist.get(nb) == want:
                cur, last = nb, step
                break
        path.append(cur)
    return path


# the order forward_first_path tries the steps in: forward, the last step, then F, B, L, R
_PREFS = {last: (_STEP[Direction.FORWARD],) + ((last,) if last else ()) + _STEPS
          for last in (None,) + _STEPS}


def synthesize_plan(known_free: set, start: tuple[int, int], goal: tuple[int, int],
                    scenario: str = '', moves_of=None) -> ActionPlan | None:
    """
    Synthesise the action plan of an episode from its moves.

    The plan of the moves that contributed: the shortest path over the cells the robot
    itself visited or sensed free (never the hidden map), so loops and back-and-forth
    moves drop out; run-length coded into Pl(lm(d), rm(d), fm(d), bm(d)). `moves_of`:
    a function that gives that path's moves at once (core.replan.forward_first_moves,
    compiled), in place of forward_first_path and moves_from_cells.
    """
    if moves_of is not None:
        moves = moves_of(known_free, start, goal)
    else:
        cells = forward_first_path(known_free, start, goal)
        moves = None if cells is None else moves_from_cells(cells)
    if not moves:
        return None
    u = total_reward([m.distance for m in moves], plan_rewards(start, goal, moves))
    return ActionPlan(moves=tuple(moves), total_reward=u, scenario=scenario)


def better(new: ActionPlan, old: ActionPlan | None) -> bool:
    """
    Return the better of two plans.

    The better plan: the one with the smaller U_j (the paper minimises total reward);
    on a tie the one with fewer moves.
    """
    if old is None:
        return True
    return (new.total_reward, len(new.moves)) < (old.total_reward, len(old.moves))


@dataclass
class PlanLibrary:
    """One action plan per structure class (output neuron)."""

    plans: dict[int, ActionPlan] = field(default_factory=dict)

    def get(self, class_id: int) -> ActionPlan | None:
        return self.plans.get(int(class_id))

    def offer(self, class_id: int, plan: ActionPlan | None, used: bool = False,
              replace_stored: bool = False) -> bool:
        """
        Store `plan` for the class if it is better (eq. 1) or replaces a failure.

        Store `plan` for the class if it is better than the stored one (eq. 1), or whatever
        its U when `replace_stored` (the stored plan failed: punished); True if stored.
        """
        class_id = int(class_id)
        old = self.plans.get(class_id)
        if old is not None and used:
            old = replace(old, uses=old.uses + 1)
            self.plans[class_id] = old
        if plan is None or class_id < 0 or not (replace_stored or better(plan, old)):
            return False
        self.plans[class_id] = replace(plan, class_id=class_id, uses=old.uses if old else 0)
        return True

    def __len__(self) -> int:
        return len(self.plans)

    def to_state(self) -> dict:
        return {str(k): p.to_dict() for k, p in sorted(self.plans.items())}

    @classmethod
    def from_state(cls, state: dict) -> 'PlanLibrary':
        return cls({int(k): ActionPlan.from_dict(v) for k, v in state.items()})
