# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
One robot's lock-step decision maker (paper, sec. 3.1).

The planner sees only its sensor readings, its own pose (from move outcomes),
the start and the goal: it never sees the map (tabula rasa). It remembers the
cells it visited or sensed free and the cells it sensed blocked, follows a
recalled action plan with the eq. 2 distance corrections, falls back to the
search strategy when the plan is blocked, and synthesises the new plan at the
end of the episode. It owns the only random generator of the system.
"""

from __future__ import annotations

from bisect import bisect_left, insort
from collections import deque
from dataclasses import dataclass, field, replace
from functools import partial
from heapq import heappop, heappush
import random
import time

import numpy as np

from .plans import (ActionPlan, better, correct_distance, plan_rewards, synthesize_plan,
                    total_reward)
from .replan import forward_first_moves, SearchFrame
from .reward import immediate_reward
from .search import SearchStrategy, Situation
from .tries import avoidance_index, find_pocket, PocketTry
from .types import Direction, EpisodeResult, Move, MoveOutcome, Recognition, SensorReading

F, B, L, R = Direction.FORWARD, Direction.BACKWARD, Direction.LEFT, Direction.RIGHT

# name: (default, min, max, description) -- the node declares these as parameters
PARAMETERS = {
    'small_step': (2, 1, 8, 'cells of a small search step (step 3)'),
    'large_step': (4, 1, 16, 'cells of a larger search step and of a backward move'),
    'move_budget': (400, 1, 100000, "moves per episode before it stops with reason 'budget'"),
    'patience': (150, 1, 100000, "moves of the paper's search before goal-directed replanning"),
    'loop_visits': (2, 2, 1000, 'search stops at one cell that count as a loop (then replanning)'),
    'delta': (1, 1, 8, 'Delta, the length learning parameter of eq. 2 (cells)'),
    'max_corrections': (4, 0, 64, 'eq. 2 Delta steps past d + shift_tolerance before a plan '
                        "move's side counts as blocked (mirror once, then search)"),
    'shift_tolerance': (2, 0, 16, "cells a plan's obstacle may have shifted: a forward plan move "
                        'runs on this far past d to contact, a sideways one probes this far '
                        'before its Delta corrections count'),
    'redraw_each_step': (False, None, None, 'literal reading: draw R every time step 3 runs'),
    'literal_reversal': (False, None, None, 'literal reading: reverse by 4 * step'),
    'memory': (True, None, None, 'B in front also when a remembered obstacle is ahead'),
    'length_learning': (True, None, None, "eq. 2: a recalled plan's move lengths follow the "
                        'sensor, d(t+1) = f(s(t+1)), and the corrected lengths are offered back '
                        'to the class; off: the stored lengths are replayed as they are'),
    'retarget': (True, None, None, "beyond the paper: the start's structure view re-targets a "
                 'recalled plan (mirrored toward the shorter side of the obstacle ahead, side '
                 'moves '
                 'as long as the view shows, needless ones skipped)'),
    'explore': (True, None, None, 'eq. 2 tried shorter: an avoidance side move of a recalled plan '
                'first goes d - Delta and checks the way (no cost: it goes on if still blocked)'),
    'explore_budget': (0.4, 0.0, 4.0, 'eq. 1 tried shorter: on a structure this robot has '
                       'solved from a stored plan before (same class, view and goal offset), '
                       'cells beyond its best walk there, as a share of it, that a try for a '
                       'shorter way may cost before it returns to that walk (times 1 + the '
                       'tries in a row there that this stopped); on its 2nd encounter the plan '
                       'goes as learnt while the sensing agrees (0: neither)'),
    'shortcut_reach': (32, 0, 256, 'issue 16: while following a recalled plan, a way over cells '
                       'sensed free in this episode (and, while the plan goes as learnt on the '
                       '2nd encounter, those sensed free there before) to a later point of the '
                       'plan (or the goal) '
                       'shorter than the plan to it is taken, when that point lies at most '
                       'this many plan cells ahead (0: the plan as stored)'),
    'retarget_past_offset': (True, None, None, 'issue 16: when a recalled plan first steps onto '
                             'the goal column far short of the obstacle, the re-targeting by the '
                             "view judges the plan's avoidance, not that offset"),
    'turn_as_stored': (True, None, None, 'issue 16: on a structure this robot met before, a '
                       "forward plan move does not run on to contact before the plan's turn when "
                       'the sensor shows that side open for the next move (it turns where it was '
                       'learnt)'),
    'pocket_turn': (True, None, None, 'issue 16: a recalled plan that goes forward into a pocket, '
                    'sideways and backward out, then on sideways, first tries the earlier turn '
                    '(sideways along the row it backs out to); back to the stored plan if the '
                    'sensor shows that row blocked'),
    'replan_after_failure': (False, None, None, 'issue 16, beyond the paper: a recalled plan '
                             'that fails (its side stays blocked after the reversal, or it is '
                             'blocked ahead) hands over to the goal-directed replanning over the '
                             "robot's own memory (off: the paper's search, steps 0-3)"),
    'pocket_replan': (12, 0, 256, 'issue 16, beyond the paper: an avoidance side move of a '
                      'recalled plan stopped at contact while the way ahead stays blocked, where '
                      'the robot sensed a wall on the other side of the move within this many '
                      'cells known free (a pocket of a look-alike structure), hands over to the '
                      'goal-directed replanning at once, no mirror (0: the mirror, then the '
                      'search or, with replan_after_failure, the replanning)'),
    'new_class_replan': (True, None, None, 'issue 16, beyond the paper: an episode with no '
                         'plan (a new class) on a robot that has solved a structure before goes '
                         'by the goal-directed replanning over its own sensing (replan_view: the '
                         "obstacles of its structure view included), not the paper's search "
                         '(steps 0-3); a tabula-rasa robot still searches'),
    'search_view_side': (True, None, None, "issue 16, beyond the paper: the search's avoidance "
                         'round starts toward the side where the structure view shows the '
                         'obstacle ahead end sooner (R is still drawn; off: R decides)'),
    'replan_memory': (4, 0, 256, 'issue 16, beyond the paper: the obstacles this robot sensed '
                      'on earlier structures of the recognised class, moved to where at least '
                      'this many of them match obstacles sensed in this episode (none on a cell '
                      'sensed free), are recalled: a recalled plan that fails there, or whose '
                      'mirror they shut, hands over to the goal-directed replanning, which knows '
                      'them until the sensor shows one free (0: off)'),
    'plan_repeats': (8, 0, 16, "times a recalled plan's avoidance (from its first side move on) "
                     'is applied again to an obstacle the plan did not expect, before the search'),
    'side_run_on': (True, None, None, 'issue 16, eq. 2 d + Delta: a side move of a recalled plan '
                    'that ends, at its stored length, below an obstacle where the plan goes '
                    'forward next runs on in Delta steps until the forward way is open (as an '
                    'avoidance move), instead of dropping the forward move and going on'),
    'view_cells': (True, None, None, 'issue 16: the cells of the structure view ahead of the '
                   'robot (what it sees of the structure from its start) count as sensed for '
                   'the plan synthesised at the end and the memory of the structure'),
    'replan_view': (True, None, None, 'issue 16: with view_cells, the obstacles of the structure '
                    'view ahead of the robot count as sensed for the goal-directed replanning '
                    '(the safety net, a pocket, a new class)'),
    'side_back_off': (4, 0, 64, 'issue 16, eq. 2: a side move of a recalled plan, before a '
                      'forward one, that stops at contact short of its stored length backs over '
                      'cells it walked in Delta steps, at most this many cells, until that side '
                      'is open, and goes on sideways there (the wall it was to pass reaches '
                      'lower: a shifted or moved look-alike); 0: off'),
    'compile_replanning': (False, None, None, 'the goal-directed replanning and the plan '
                           'synthesis run compiled (core.replan, numba; the same ways and '
                           'plans, several times faster on big maps): the first replanning '
                           'loads numba (about 0.45 s of CPU, a cold compile seconds); off: '
                           'the Python search'),
    'back_off': (4, 0, 64, 'issue 16, eq. 2 d - Delta: where a forward move of a recalled '
                 "plan ends and the sensor shows the plan's next side move blocked nearer than "
                 'its stored length, the robot backs over cells it walked in Delta steps, at '
                 'most this many cells, until that side is open (the obstacle came toward the '
                 'robot); forward again to where it was if it never opens (0: off)'),
}


@dataclass
class EpisodeSummary:
    """What the planner knows about the finished episode."""

    reached_goal: bool
    stop_reason: str
    path_length: int
    moves: int
    collisions: int
    total_reward: float
    used_plan: bool
    searched: bool
    corrections: int = 0
    plan_failed: bool = False
    replanned: bool = False
    reversed: bool = False  # noqa: A003 (a results.json key)
    explored: bool = False                      # a plan move tried shorter (eq. 2, `explore`)
    plan_failed_at: int | None = None           # index of the plan move where the plan was left
    fallback_reason: str | None = None          # why the robot fell back to the search
    trace: list = field(default_factory=list)   # the Moves issued, in order

    def to_result(self, index: int, phase: str, scenario: str, paradigm: str,
                  recognition: Recognition, knowledge_level: float, n_classes: int,
                  shortest_path: int = 0) -> EpisodeResult:
        return EpisodeResult(
            index=index,
            phase=phase,
            scenario=scenario,
            paradigm=paradigm,
            class_id=recognition.class_id,
            new_class=recognition.new_class,
            used_plan=self.used_plan,
            searched=self.searched,
            reached_goal=self.reached_goal,
            stop_reason=self.stop_reason,
            path_length=self.path_length,
            moves=self.moves,
            collisions=self.collisions,
            total_reward=self.total_reward,
            knowledge_level=knowledge_level,
            n_classes=n_classes,
            shortest_path=shortest_path,
            extra={
                'corrections': self.corrections,
                'plan_failed': self.plan_failed,
                'replanned': self.replanned,
                'reversed': self.reversed,
                'explored': self.explored,
                'plan_failed_at': self.plan_failed_at,
                'fallback_reason': self.fallback_reason,
            },
        )


class Planner:
    """
    Planner(seed, **params); begin_episode / decide / observe / finish (docs/architecture.md).

    Parameters (see PARAMETERS for ranges): small_step, large_step, move_budget,
    patience, delta, max_corrections, redraw_each_step, literal_reversal, memory.
    """

    def __init__(self, seed: int | None = None, **params):
        unknown = set(params) - set(PARAMETERS)
        if unknown:
            raise TypeError(f'unknown planner parameter(s): {sorted(unknown)}')
        p = {k: v[0] for k, v in PARAMETERS.items()}
        p.update(params)
        for k, (_, lo, hi, _) in PARAMETERS.items():
            if lo is not None and not lo <= p[k] <= hi:
                raise ValueError(f'{k}={p[k]} outside [{lo}, {hi}]')
        self.params = p
        self.seed = seed if seed is not None else time.time_ns()  # the local computer timer
        self.rng = random.Random(self.seed)                        # the only random generator
        self.strategy = SearchStrategy(p['small_step'], max(p['small_step'], p['large_step']),
                                       p['redraw_each_step'], p['literal_reversal'])
        self._active = False
        self._unrecorded = None             # a step observe left to record_step
        # the robot's own experience of structures it solved: key -> cells sensed (_Memory)
        self.memory: dict = {}
        # per class, the obstacles each of its last episodes sensed, relative to its start
        # (one world each; replan_memory)
        self.shapes: dict = {}

    # --- the robot's own experience of structures ---------------------------------
    def memory_snapshot(self) -> dict:
        """
        Return the structure memory as it is now, for restore_memory.

        An episode never changes a remembered entry in place (_mark_unstable and
        _remember_structure put a changed copy under its key), so a copy of the dict is
        the whole memory (with the shapes of each class, replaced, never changed in place):
        an episode run again (its commit refused) starts from it.
        """
        return {'structures': dict(self.memory), 'shapes': dict(self.shapes)}

    def restore_memory(self, snapshot: dict) -> None:
        """Put back the structure memory of memory_snapshot (an episode run again)."""
        self.memory = dict(snapshot['structures'])
        self.shapes = dict(snapshot['shapes'])

    def _mark_unstable(self) -> None:
        """Remember that this structure was sensed otherwise than before: not one world."""
        key = self._memory_key
        self.memory[key] = replace(self.memory[key], unstable=True)

    # --- episode -------------------------------------------------------------
    def begin_episode(self, start, goal, recognition: Recognition | None = None,
                      plan: ActionPlan | None = None, view=None, view_robot=None) -> None:
        self.start = (int(start[0]), int(start[1]))
        self.goal = (int(goal[0]), int(goal[1]))
        self.recognition = recognition
        self.plan = plan
        self.pos = self.start
        self.known_free: set = {self.start}
        self.walked: set = {self.start}     # cells moved over (the memory's walk)
        self._unrecorded = None             # (before, outcome) observe left to record_step
        self.known_blocked = BlockedCells()
        # [direction, stored length d, cells moved so far, clearance it must open (None: not
        # decided)]
        self.queue = deque([m.direction, m.distance, 0, None]
                           for m in plan.moves) if plan else deque()
        self.segments = list(self.queue)    # the same lists, kept after they leave the queue
        self.plan_failed_at: int | None = None
        self.fallback_reason: str | None = None
        self.repeats = 0                    # times the plan's avoidance was applied again
        self.explored = False               # a side move tried d - Delta (eq. 2 exploration)
        self.retargeted = False
        self.view = view if self.params['retarget'] else None
        self._raw_view = view
        self._raw_rows = None               # the same as lists (_view_rows)
        self.view_robot = view_robot
        self._start_view = (view, view_robot) if (self.params['view_cells'] and view is not None
                                                  and view_robot is not None) else None
        self._start_span = None             # free cells left and right at the start (decide)
        self._start_cells = None            # _view_cells of the start's view (_start_view_cells)
        self.view_free = self.view_blocked = frozenset()
        self._retarget()
        self.reversed = False
        self._short = None                  # the shortcut being followed (_shortcut_move)
        self.shortcuts = 0                  # shortcuts taken in this episode
        self._shortcut_blocked = False      # one was blocked: the plan as it is from then on
        self._field = None                  # replanning's cached way (_replan_move)
        self._view_known = False            # the view's obstacles added (_replan_move)
        self._learnt: dict = {}             # replanning's learnt h (Adaptive A*, _a_star)
        self._recalled = None               # [obstacles recalled, blocked for the replanning]
        self._recall_at = 0                 # obstacles sensed at the last recall (replan_memory)
        self._frame = None                  # the compiled search's arrays (core.replan)
        self._compiled = self.params['compile_replanning']
        self.mode = 'plan' if plan is not None and plan.moves else 'search'
        self._new_replan = (self.mode == 'search' and self.params['new_class_replan']
                            and bool(self.memory))
        if self._new_replan:                # issue 16: experience of other structures
            self.mode, self.replanned = 'replan', True
        self._memory_key = _memory_key(recognition, view, self.start, self.goal)
        self.pocket = self._pocket_try()
        self._pocket_back = None            # the cell the failed earlier turn goes back to
        self._backing = None                # [forward segment, cells backed, given up] (back_off)
        self._side_backing = None           # [side move, cells backed, given up]
        self._try_shorter(plan)
        self.pending: str | None = None     # what the issued move was for
        self.block_row: int | None = None   # row of the obstacle that last blocked the search
        self.trace: list[Move] = []
        self.branches: list[str] = []       # why each move was made (plan, follow_P, avoid, ...)
        self.rewards: list[float] = []
        self.distances: list[int] = []
        self.path_length = self.collisions = self.corrections = 0
        self.used_plan = self.searched = self.plan_failed = self.replanned = False
        self.stop_reason = ''
        self.stops: dict = {}               # search stops per cell (loop detection)
        self.strategy.reset()
        self._active = True

    def decide(self, reading: SensorReading) -> Move | None:
        """Return the next move, or None when the goal is reached or the move budget is spent."""
        if not self._active:
            raise RuntimeError('decide() outside an episode')
        self._remember(reading)
        if self._start_span is None:            # the first reading: at the start (_view_cells)
            self._start_span = (reading.free_left, reading.free_right)
        if self.pos == self.goal:
            self.stop_reason = 'goal'
            return None
        if len(self.trace) >= self.params['move_budget']:
            self.stop_reason = 'budget'
            return None
        move = None
        if self.mode in ('explore', 'return'):
            move = self._explore_move(reading)
        if self.mode == 'plan':
            move = self._plan_move(reading)
        if move is None and self.mode == 'search':
            self.stops[self.pos] = self.stops.get(self.pos, 0) + 1
            if (len(self.trace) >= self.params['patience']
                    or self.stops[self.pos] >= self.params['loop_visits']):
                self.mode, self.replanned = 'replan', True
        if move is None and self.mode == 'search':
            move = self._search_move(reading)
        if move is None:                                # "replan", or the search is stuck
            self.mode, self.replanned = 'replan', True
            move = self._replan_move(reading)
        if move is None:
            self.stop_reason = 'no way to the goal is known'
            return None
        self.trace.append(move)
        self.branches.append(self.pending or '')
        return move

    def observe(self, outcome: MoveOutcome, record: bool = True) -> None:
        """
        Take the outcome of the last move: the robot's new state, what the move showed.

        With `record` False, what only `finish` reads (the reward r(s, a) and distance of
        the move, eq. 1) waits for `record_step`: a lock-step node calls that once the
        next move is out, off the step's critical path. The next observe and finish record
        a waiting step first, so the figures are the same. The cells walked are kept at
        once: decide reads them (a back-off goes back over walked cells only).
        """
        if self._unrecorded is not None:
            self.record_step()
        before = self.pos
        self.pos = tuple(outcome.position)
        d = outcome.move.direction
        dr, dc = d.delta
        r, c = before
        free, walked = self.known_free.add, self.walked.add
        for k in range(1, outcome.moved + 1):
            cell = (r + dr * k, c + dc * k)
            free(cell)
            walked(cell)
        if outcome.collision:
            self.collisions += 1
            self.known_blocked.add((self.pos[0] + dr, self.pos[1] + dc))
        self.path_length += outcome.moved
        if record:
            self._record(before, outcome)
        else:
            self._unrecorded = (before, outcome)
        if self.pending == 'plan' and self.queue:
            self.queue[0][2] += outcome.moved
            self.used_plan = True
        if self.pending in ('explore', 'return', 'shortcut', 'pocket'):
            self.used_plan = True               # the stored plan bounds and backs the try
        strategy = self.strategy
        if strategy.active or strategy.reversing:   # else its observe does nothing (a call
            strategy.observe(outcome)               # saved at each replanning move)
        self.pending = None

    def record_step(self) -> None:
        """Record the step an `observe(..., record=False)` left waiting (none: nothing)."""
        step, self._unrecorded = self._unrecorded, None
        if step is not None:
            self._record(*step)

    def _record(self, before: tuple[int, int], outcome: MoveOutcome) -> None:
        """Keep a move's reward r(s, a) and its distance (eq. 1)."""
        self.rewards.append(immediate_reward(before, outcome, self.goal))        # r(s, a)
        moved = outcome.moved
        self.distances.append(moved if moved > 1 else 1)            # max(): slower

    def finish(self) -> tuple[EpisodeSummary, ActionPlan | None]:
        """Return the episode summary and the plan synthesised from it (None: goal not reached)."""
        self.record_step()
        reached = self.pos == self.goal
        if not self.stop_reason:
            self.stop_reason = 'goal' if reached else 'stopped'
        summary = EpisodeSummary(
            reached_goal=reached, stop_reason=self.stop_reason, path_length=self.path_length,
            moves=len(self.trace), collisions=self.collisions,
            total_reward=total_reward(self.distances, self.rewards),              # U, eq. 1
            used_plan=self.used_plan, searched=self.searched, corrections=self.corrections,
            plan_failed=self.plan_failed, replanned=self.replanned, reversed=self.reversed,
            explored=self.explored, plan_failed_at=self.plan_failed_at,
            fallback_reason=self.fallback_reason,
            trace=list(self.trace))
        plan = None
        if reached:
            if self._start_view is not None and self._start_span is not None:
                free, self.view_blocked = self._start_view_cells()
                self.view_free = free - self.known_blocked
            plan = synthesize_plan(self.known_free | self.view_free, self.start, self.goal,
                                   moves_of=forward_first_moves if self._compiled else None)
            corrected = self._corrected_plan()
            if corrected is not None and (plan is None or better(corrected, plan)):
                plan = corrected
            if plan is not None and self.recognition is not None:
                plan = ActionPlan(plan.moves, plan.total_reward, self.recognition.class_id)
            self._remember_structure(plan)
        self._active = False
        return summary, plan

    def _start_view_cells(self) -> tuple[set, set]:
        """
        Return the start's structure view's free and blocked cells ahead (_view_cells).

        Computed once an episode (the view, start, goal and the first reading's span are
        fixed by then): the replanning and the plan synthesis both read them. Not changed
        in place by either.
        """
        if self._start_cells is None:
            self._start_cells = _view_cells(*self._start_view, self.start, self.goal,
                                            self._start_span)
        return self._start_cells

    def _corrected_plan(self) -> ActionPlan | None:
        """
        Return the recalled plan with the lengths the sensor corrected (eq. 2).

        The recalled plan with each move's length corrected by c(d) (eq. 2) toward the
        length d(t+1) the sensor made the robot move, when it was followed to the goal
        without falling back to the search: the candidate the length learning offers.
        """
        if (not self.params['length_learning'] or self.plan is None or not self.used_plan
                or self.plan_failed_at is not None or self.shortcuts):
            return None
        delta = self.params['delta']
        moves = tuple(Move(seg[0], correct_distance(seg[1], abs(seg[2]), delta)
                           if seg[2] else seg[1]) for seg in self.segments)
        # followed from the start it ends at the goal only if every move's d(t+1) was reached
        pos = self.start
        for m in moves:
            dr, dc = m.direction.delta
            pos = (pos[0] + dr * m.distance, pos[1] + dc * m.distance)
        if pos != self.goal:
            return None
        u = total_reward([m.distance for m in moves], plan_rewards(self.start, self.goal, moves))
        return ActionPlan(moves=moves, total_reward=u)

    def _retarget(self) -> bool:
        """
        Point the plan's avoidance at the side where the obstacle ends sooner.

        Point the plan's avoidance at the side where the obstacle ahead ends sooner, as the
        structure view shows it from here: the plan's side moves are mirrored (L <-> R, the
        paper's 'opposite direction') when its next one goes the other way and is too short to
        clear the obstacle on its own side (else the experience wins). True if mirrored.
        """
        if self.view is None or self.view_robot is None:
            return False
        first = next((item for item in self.queue if item[0] in (L, R)), None)
        here = self._view_cell()
        if self.params['retarget_past_offset'] and first is not None:
            found = avoidance_index(self.view, here, self.queue, self.goal[1] - self.pos[1],
                                    1 + self.params['shift_tolerance'])
            if found is not None:                # judged at the avoidance, not the offset
                first, here = self.queue[found[0]], found[1]
        side = shorter_side(self._view_rows(), here) if first is not None else None
        if side is None or first[0] == side:
            return False
        mine = view_clearance(self._view_rows(), here, first[0])
        if mine is not None and first[1] >= mine:
            return False  # the plan's own side move clears it: experience wins
        for item in self.queue:
            if item[0] in (L, R):
                item[0] = item[0].opposite
        self.retargeted = True
        return True

    # --- reinforcement that keeps improving a plan (eq. 1, issue 16) ----------
    def _met_before(self) -> bool:
        """Tell whether this robot met this structure before (its memory, not the class)."""
        seen = self.memory.get(self._memory_key) if self._memory_key is not None else None
        return seen is not None and not seen.unstable

    def _pocket_try(self) -> PocketTry | None:
        """
        Put the earlier turn past the plan's first pocket in its queue (core.tries).

        Not tried again on a structure where the sensor showed it blocked (the memory keeps
        that): the tries for a shorter way (_try_shorter), which a pending turn holds back,
        take over there.
        """
        if not self.params['pocket_turn'] or not self.params['length_learning']:
            return None
        if not self._met_before():
            return None                     # only where this robot met this structure before
        if self.memory[self._memory_key].pocket_failed:
            return None                     # shown blocked there before: the tries go on
        i = find_pocket(self.queue)
        if i is None:
            return None
        pocket = PocketTry(self.queue, i)
        self.queue = deque(pocket.apply())
        self.segments = list(self.queue)
        self.explored = True                # a try, not a search (results.json `explored`)
        return pocket

    def _pocket_move(self, reading: SensorReading, seg) -> Move | None:
        """
        Go back along an earlier turn the sensor showed blocked, then the plan as stored.

        `seg` (when given) is the earlier turn's side move, stopped short: the queue gets
        the stored plan's moves from where the turn began (core.tries.PocketTry.restore).
        """
        if seg is not None:
            (d, k), items = self.pocket.restore(seg)
            self.queue = deque(items)
            self.shortcuts += 1             # the walk no longer matches one plan's moves
            dr, dc = d.delta
            self._pocket_back = (self.pos[0] + dr * k, self.pos[1] + dc * k)
        target = self._pocket_back
        if target is None or target == self.pos:
            self._pocket_back = None
            return None
        k = abs(target[0] - self.pos[0]) + abs(target[1] - self.pos[1])
        d = _BY_DELTA[((target[0] - self.pos[0]) // k, (target[1] - self.pos[1]) // k)]
        n = min(k, reading.free(d))
        if n == 0:
            self._pocket_back = None
            return None
        self.pending = 'pocket'
        return Move(d, n)

    def _try_shorter(self, plan: ActionPlan | None) -> None:
        """
        Start a try for a shorter way, or follow the known one, when experience allows it.

        On a structure this robot met before (same class, structure view and goal offset:
        its memory of it, _remember_structure) where no episode sensed a cell otherwise
        than remembered: on the 2nd encounter the stored plan is followed as learnt
        (_follow_as_learnt). Once an episode there sensed the obstacles it remembered (one
        world, not look-alikes) and it has walked there from a stored plan (its best walk),
        the known way is the shortest over the cells it sensed free there. If the way
        through the cells not known blocked (unknown cells taken as free) is shorter than
        both, and fewer than _TRIES tries there failed, it tries that way: a try may cost at
        most explore_budget x (1 + the tries in a row there that stopped where their budget
        ended, so that the next one reaches further) x the shorter of them beyond it
        (_explore_move), and goes on along the known way when it finds nothing shorter.
        Else it follows the known way, never longer than its best walk. A cell sensed
        otherwise than remembered ends either at once. Eq. 1 decides at commit whether the
        class's plan changes.
        """
        self.budget = 0
        self.tried = False                  # this episode tried a shorter way
        self.cut = False                    # its try stopped where the budget ended
        self.literal = False                # the stored plan as learnt, while memory vouches
        self.plan_cells: set = set()        # cells remembered free there (the best walk's too)
        self.prior_blocked: set = set()     # cells remembered blocked there
        if (plan is None or self.params['explore_budget'] <= 0 or self._memory_key is None
                or self.pocket is not None):
            return                          # (an earlier turn past a pocket is tried first)
        seen = self.memory.get(self._memory_key)
        if seen is None or seen.unstable:
            return
        dr, dc = self.start[0] - seen.origin[0], self.start[1] - seen.origin[1]
        self.prior_blocked = _shift(seen.blocked, dr, dc)
        self.plan_cells = _shift(seen.walk | seen.free, dr, dc)
        known = _distances_to(self.goal, self.plan_cells).get(self.start)
        walk = seen.length if seen.walk else None
        if walk is None or not seen.confirmed:
            if walk is None:
                self._follow_as_learnt(plan)
            return
        base = walk if known is None else min(known, walk)
        self.budget = base + int(self.params['explore_budget'] * (1 + seen.cut) * base)
        way = self._optimistic_rest(self.start)
        if way is not None and way < base and seen.failed < _TRIES:
            self.mode = 'explore'
            self.tried = True
        elif known is not None:
            self.mode = 'return'                # the known way, never longer than the walk
        else:
            return
        self.explored = True

    def _follow_as_learnt(self, plan: ActionPlan) -> None:
        """
        Follow the stored plan's moves as learnt on the 2nd encounter of a structure.

        The plan was synthesised from what this robot sensed free there (the shortest way over
        those cells), so while its sensing agrees with that memory each move goes its stored
        length (no run-on, re-targeting or other eq. 2 correction, which can lead off that
        way, _literal_move). A cell sensed otherwise than remembered (another world that looks
        alike), or a move the sensor shows blocked, hands the plan from that move on to eq. 2.
        """
        self.literal = True
        if self.retargeted:                     # the directions as learnt, not mirrored
            for item, m in zip(self.queue, plan.moves):
                item[0] = m.direction
            self.retargeted = False

    def _literal_move(self, reading: SensorReading) -> Move | None:
        """Return the next plan move at its stored length (_follow_as_learnt), or None."""
        if self.known_blocked & self.plan_cells or self.known_free & self.prior_blocked:
            self._mark_unstable()
            self.literal = False
            return None
        while self.queue:
            seg = self.queue[0]
            rest = seg[1] - seg[2]
            if rest <= 0:
                self.queue.popleft()
                continue
            free = reading.free(seg[0])
            if free == 0:
                break
            return self._issue(Move(seg[0], self._reach(rest, free, reading.far_range, 0)))
        self.literal = False
        return None

    def _optimistic_rest(self, pos) -> int | None:
        """
        Return the length of the shortest way to the goal through cells not known blocked.

        Cells known blocked: sensed blocked in this episode or, unless sensed free since, in
        the earlier episodes on this structure; every other cell counts as free (A*).
        """
        blocked = (self.prior_blocked - self.known_free) | self.known_blocked
        ends = (self.goal, pos, self.start)
        rows = [x[0] for x in ends] + [x[0] for x in blocked]
        cols = [x[1] for x in ends] + [x[1] for x in blocked]
        inside = _Box(min(rows) - 1, max(rows) + 1, min(cols) - 1, max(cols) + 1)
        found = _a_star(pos, {self.goal: 0}, blocked, inside, self.goal)
        if found is None:
            self._optimistic_way = {}
            return None
        way, rest = _link_way(pos, *found, self.goal, {self.goal: None}, {self.goal: 0})
        self._optimistic_way = way
        return rest.get(pos)

    def _explore_move(self, reading: SensorReading) -> Move | None:
        """
        Return the next move of the try for a shorter way, or of the known way.

        'explore': along the optimistic way (_optimistic_rest), only over cells the sensor
        shows free, and only as far as the known way to the goal from where the move ends
        (over the cells known free: this episode's and those remembered there, its best
        walk among them) keeps the episode within the budget; when no such move is left, or
        the optimistic way is no shorter than the known one, 'return': along the known
        way. A cell sensed otherwise than remembered means another world that looks alike:
        the structure is marked so and the recalled plan leads on (eq. 2, _plan_move).
        """
        if self.known_blocked & self.plan_cells or self.known_free & self.prior_blocked:
            self._mark_unstable()
            self.mode = 'plan'
            return None
        known = (self.known_free | self.plan_cells) - self.known_blocked
        dist = _distances_to(self.goal, known)
        here = dist.get(self.pos)
        if here is None:
            return self._fail_plan('the remembered way to the goal is not known from here')
        if self.mode == 'explore':
            opt = self._optimistic_rest(self.pos)
            move = self._explore_step(reading, dist) if opt is not None and opt < here else None
            if move is not None:
                self.pending = 'explore'
                return move
            self.cut = opt is not None and opt < here   # stopped by its budget, not a wall
            self.mode = 'return'
        (r, c), best = self.pos, None
        for d in Direction:
            dr, dc = d.delta
            free = reading.free(d)
            limit = free if free < reading.far_range else here   # stop at an obstacle in sight
            n = 0
            while n < limit and dist.get((r + dr * (n + 1), c + dc * (n + 1))) == here - n - 1:
                n += 1
            if n and (best is None or n > best.distance):
                best = Move(d, n)
        if best is None:
            return self._fail_plan('the remembered way to the goal is blocked')
        self.pending = 'return'
        return best

    def _explore_step(self, reading: SensorReading, dist: dict) -> Move | None:
        """One straight move along the optimistic way that keeps the episode within budget."""
        way = self._optimistic_way
        nxt = way.get(self.pos)
        if nxt is None:
            return None
        d = _BY_DELTA[(nxt[0] - self.pos[0], nxt[1] - self.pos[1])]
        dr, dc = d.delta
        n, cur = 0, self.pos
        while n < reading.free(d) and way.get(cur) == (cur[0] + dr, cur[1] + dc):
            cur, n = way[cur], n + 1
        for k in range(n, 0, -1):
            end = (self.pos[0] + dr * k, self.pos[1] + dc * k)
            back = dist.get(end)
            if back is not None and self.path_length + k + back <= self.budget:
                return Move(d, k)
        return None

    def _remember_structure(self, plan: ActionPlan | None) -> None:
        """
        Keep what this episode sensed on its structure (the robot's own experience).

        Under the key of class, structure view and goal offset: the cells sensed blocked and
        those sensed free (added to what earlier episodes sensed there, less what this one
        sensed otherwise; in the frame of the latest start), whether it is one world
        (_SAME_WORLD; no episode sensed a cell otherwise than remembered), whether an earlier
        turn past a pocket was blocked there and, when a stored plan was followed (or a way
        tried) to the goal without the search, the cells walked if the walk is the shortest
        there so far. A structure met once costs no copy: its cells are this episode's own
        sets.
        """
        key = self._memory_key
        if key is None or plan is None:
            return
        free, blocked = self.known_free, self.known_blocked
        if self.view_free or self.view_blocked:     # what the view showed at the start
            free, blocked = free | self.view_free, blocked | self.view_blocked
        sr, sc = self.start
        shape = frozenset((r - sr, c - sc) for r, c in blocked if min(r, c) >= 0)
        if shape:                                   # this world's obstacles (replan_memory)
            self.shapes[key[0]] = (self.shapes.get(key[0], ()) + (shape,))[-_SHAPES:]
        seen = self.memory.pop(key, None)
        if seen is None:
            seen = _Memory(self.start, blocked, free)
        else:
            seen = replace(seen)                # changed as a copy (memory_snapshot)
            dr, dc = self.start[0] - seen.origin[0], self.start[1] - seen.origin[1]
            seen.origin = self.start
            seen.blocked, seen.free = _shift(seen.blocked, dr, dc), _shift(seen.free, dr, dc)
            seen.walk = _shift(seen.walk, dr, dc)
            if not self.tried and seen.blocked and blocked:
                # the obstacles this episode sensed were (almost all) sensed there before:
                # one world, not look-alikes (a shifted obstacle is sensed in other cells)
                seen.confirmed |= len(blocked & seen.blocked) >= _SAME_WORLD * len(blocked)
            if seen.blocked & free or seen.free & blocked:
                seen.unstable = True            # sensed otherwise than before: not one world
            seen.blocked = (seen.blocked - free) | blocked
            seen.free = (seen.free - blocked) | free
        seen.pocket_failed |= self.pocket is not None and not self.pocket.active
        if self.used_plan and not self.searched and self.plan_failed_at is None:
            shorter = not seen.walk or self.path_length < seen.length
            if self.tried:
                seen.failed += 0 if shorter else 1
                seen.cut = seen.cut + 1 if self.cut and not shorter else 0
            if shorter:
                seen.walk, seen.length = self.walked, self.path_length
        self.memory[key] = seen                 # the most recent last
        while len(self.memory) > _MEMORY_SIZE:
            self.memory.pop(next(iter(self.memory)))

    def _view_rows(self) -> list:
        """Return the structure view taken at the start as lists (view_rows), once an episode."""
        if self._raw_rows is None:
            self._raw_rows = view_rows(self._raw_view)
        return self._raw_rows

    def _view_cell(self) -> tuple[int, int]:
        """Return the robot's cell in the structure view taken at the start."""
        return (self.view_robot[0] + self.pos[0] - self.start[0],
                self.view_robot[1] + self.pos[1] - self.start[1])

    def _view_clearance(self, side: Direction) -> int | None:
        """view_clearance from here in the structure view taken at the start (None without one)."""
        if self.view is None or self.view_robot is None:
            return None
        return view_clearance(self._view_rows(), self._view_cell(), side)

    def _column_clear(self) -> bool:
        """
        Tell whether the structure view shows the way to the goal row free.

        The structure view shows the robot's column free up to the goal row (False without a
        view, or when the goal row lies beyond the view: what is there is not known).
        """
        if self.view is None or self.view_robot is None:
            return False
        r, c = self._view_cell()
        top = self.view_robot[0] + self.goal[0] - self.start[0]      # the goal row in the view
        v = self.view
        return 0 <= c < v.shape[1] and 0 <= top <= r and not np.any(v[top:min(r, v.shape[0]), c])

    def _reanchor(self) -> bool:
        """
        Apply the plan's avoidance again to an obstacle it did not expect.

        An obstacle in front that the plan did not expect (the plan is done, or it goes
        forward here): apply the plan's avoidance again from here, its moves from the first
        side move on, as the paradigm it is (sec. 3.1), at most plan_repeats times.
        """
        if not self.params['length_learning'] or self.repeats >= self.params['plan_repeats']:
            return False
        first = next((i for i, seg in enumerate(self.segments) if seg[0] in (L, R)), None)
        if first is None:
            return False
        self.repeats += 1
        self.reversed = False
        self.queue = deque([seg[0], seg[1], 0, None] for seg in self.segments[first:])
        self._retarget()
        return True

    def _plan_step(self) -> int:
        """Index (in the recalled plan) of the move being followed."""
        return len(self.segments) - len(self.queue)

    def _fall_back(self, reason: str) -> None:
        """Record where and why the plan was left for the search (results.json)."""
        if self.plan_failed_at is None:
            self.plan_failed_at, self.fallback_reason = self._plan_step(), reason

    # --- memory --------------------------------------------------------------
    def _remember(self, reading: SensorReading) -> None:
        """Cells seen free by the far loop, and the first blocked cell when one is in range."""
        r, c = self.pos
        free, blocked, far = self.known_free, self.known_blocked, reading.far_range
        free.add(self.pos)
        # one direction after the other, unrolled (the loop over a tuple of directions costs
        # more than the adds), the cells in the order of one add per cell (the same sets);
        # a cell known blocked costs no BlockedCells.add call
        add = free.add
        f = reading.free_front
        for k in range(1, f + 1):
            add((r - k, c))
        if f < far and (r - f - 1, c) not in blocked:
            blocked.add((r - f - 1, c))
        f = reading.free_back
        for k in range(1, f + 1):
            add((r + k, c))
        if f < far and (r + f + 1, c) not in blocked:
            blocked.add((r + f + 1, c))
        f = reading.free_left
        for k in range(1, f + 1):
            add((r, c - k))
        if f < far and (r, c - f - 1) not in blocked:
            blocked.add((r, c - f - 1))
        f = reading.free_right
        for k in range(1, f + 1):
            add((r, c + k))
        if f < far and (r, c + f + 1) not in blocked:
            blocked.add((r, c + f + 1))

    def _known_ahead(self, col: int) -> bool:
        """Return a remembered obstacle in `col` between the robot and the goal row."""
        rows = self.known_blocked.rows_of.get(col)
        if not rows:
            return False
        i = bisect_left(rows, self.goal[0])             # the first blocked row >= the goal row
        return i < len(rows) and rows[i] < self.pos[0]

    def _obstacle_row_ahead(self) -> int:
        """Row of the obstacle in front: the nearest remembered blocked cell ahead."""
        r, c = self.pos
        rows = self.known_blocked.rows_of.get(c, ())
        i = bisect_left(rows, r) - 1                    # the last blocked row < r
        if i >= 0 and rows[i] >= self.goal[0]:
            return rows[i]
        return r - 1

    # --- following an experienced plan, eq. 2 driven by the sensor -----------
    def _plan_move(self, reading: SensorReading) -> Move | None:
        """
        Return the next move of the recalled plan, used as a paradigm (docs/paper-readings.md).

        Each plan move keeps its direction; its length d is the stored length corrected
        by the sensor, d(t+1) = f(s(t+1)) (eq. 2): a forward move runs its stored length,
        cut at contact (d - Delta) or run on to contact within shift_tolerance past d
        before a turn (d + Delta); a sideways (or backward) move before a forward
        (sideways) one is the avoidance: it runs its stored length, cut at contact,
        then continues in steps of Delta (d + Delta) until the way the next move needs
        is clear. A side that stays blocked past d + shift_tolerance + max_corrections
        Delta steps is reversed once (the plan is mirrored, the paper's opposite
        direction); a second failure, or a blocked forward move the plan does not
        expect, hands over to the search.
        """
        p = self.params
        if not p['length_learning']:
            return self._replay_move(reading)
        if self.literal and p['shortcut_reach'] and (self.queue or self._short is not None):
            # a shortcut over cells sensed free, here and there before (_sensed_free)
            move = self._shortcut_move(reading)
            if move is not None:
                self.pending = 'shortcut'
                return move
        if self.literal:
            move = self._literal_move(reading)
            if move is not None:
                return move
        if self._pocket_back is not None:
            move = self._pocket_move(reading, None)
            if move is not None:
                return move
        if p['shortcut_reach'] and self.queue:
            move = self._shortcut_move(reading)
            if move is not None:
                self.pending = 'shortcut'
                return move
        tol, delta, far = p['shift_tolerance'], p['delta'], reading.far_range
        while self.queue:
            seg = self.queue[0]
            d, want, done = seg[0], seg[1], seg[2]
            nxt = self.queue[1][0] if len(self.queue) > 1 else None
            nxt_len = self.queue[1][1] if len(self.queue) > 1 else 0
            free = reading.free(d)
            if self.pocket is not None and self.pocket.failed(seg, free, reading.free_front,
                                                              far):
                move = self._pocket_move(reading, seg)
                if move is not None:
                    return move
                continue
            (r, c), (gr, gc) = self.pos, self.goal
            rows_left = r - gr
            if d == F:
                move = self._back_off(reading, seg, nxt, nxt_len) if (
                    p['back_off'] and nxt in (L, R) and rows_left > 0
                    and (done >= want or free == 0)) else None
                if move is not None:
                    return move
                done = seg[2]                           # less what was backed, if it gave up
                back = self._backing
                if back is not None and back[0] is seg and back[1] and not back[2]:
                    self.queue.popleft()                # backed to where the side is open
                    continue
                if free == 0 and nxt not in (L, R) and done < want - tol and rows_left > 0:
                    if self._reanchor():
                        continue
                    return self._fail_plan('blocked ahead where the plan goes forward')
                if rows_left <= 0 or free == 0:
                    if done < want:
                        self.corrections += 1          # d(t+1) < d: the obstacle is nearer
                    self.queue.popleft()
                    continue
                if done >= want:
                    # run on to contact when it is in sight within the tolerance
                    if (nxt in (L, R) and free < far and done + free <= want + tol
                            and (self.pocket is None or seg is not self.pocket.forward)
                            and not (p['turn_as_stored'] and self._met_before()
                                     and reading.free(nxt) >= min(nxt_len, far))):
                        self.corrections += 1          # d(t+1) > d
                        return self._issue(Move(F, min(free, rows_left)))
                    self.queue.popleft()
                    continue
                return self._issue(Move(F, min(self._reach(want - done, free, far, 0),
                                               rows_left)))
            lateral = d in (L, R)
            guard = F if lateral else nxt           # the way this move opens
            if seg[3] is None:                      # decided when the move starts
                need = max(1, min(far, nxt_len, rows_left if guard == F else far))
                opens = nxt == F if lateral else nxt in (L, R)
                seg[3] = need if opens and reading.free(guard) < need else 0
                if opens and not seg[3] and done == 0 and (d == B or self._column_clear()):
                    self.corrections += 1          # d(t+1) = 0: the way is open already
                    self.queue.popleft()
                    continue
                if seg[3] and lateral and done == 0:
                    seen = self._view_clearance(d)
                    if seen is not None and seen != want:
                        self.corrections += 1      # d(t+1) = f(s(t+1)): the view shows the end
                        seg[1] = want = seen
                    if seen is None and p['explore'] and want > delta:
                        self.explored = True       # d - Delta first (eq. 2), then on if blocked
                        return self._issue(Move(d, min(self._reach(want, free, far, 0),
                                                       want - delta)))
            need = seg[3]
            if need:                                # "until the way is clear"
                if done > 0 and reading.free(guard) >= need:
                    if done < want:
                        self.corrections += 1          # d(t+1) < d
                    self.queue.popleft()
                    continue
                limit = want + tol + delta * p['max_corrections']
                if free == 0 or done >= limit:
                    if lateral and free == 0 and self._mirror_shut(seg):
                        return self._fail_plan('the side the plan avoids on is shut at '
                                               'contact', replan=True)
                    if lateral and not self.reversed and self._recalled_shut(seg):
                        return self._fail_plan('the side the plan avoids on stays blocked '
                                               'where its obstacles are recalled', replan=True)
                    if lateral and self._reverse_plan():
                        continue
                    if not lateral and free > 0:
                        self.queue.popleft()           # let the sideways move try
                        continue
                    return self._fail_plan('the side the plan avoids on stays blocked'
                                           if lateral else 'blocked where the plan backs out')
                if done < want:
                    step = self._reach(want - done, free, far, 0)
                else:
                    if done >= want:
                        self.corrections += 1          # d(t+1) > d: d + Delta
                    step = min(delta, free)
                return self._issue(Move(d, step))
            # a move with nothing to open: its stored length, cut by what the sensor sees
            if (p['side_run_on'] and lateral and nxt == F and done >= want and free > 0
                    and rows_left > 0 and reading.free_front == 0):
                # the forward move the side move led to is blocked at once: the obstacle
                # shifted sideways, so d + Delta (eq. 2) until the way forward is open
                seg[3] = max(1, min(far, nxt_len, rows_left))
                continue
            side = self._side_backing
            if (p['side_back_off'] and lateral and nxt == F and done < want and rows_left > 0
                    and (free == 0 or (side is not None and side[0] is seg and side[1]))):
                move = self._side_back_off(reading, seg)     # cut at contact: back, then on
                if move is not None:
                    return move
            if done >= want or free == 0:
                if done < want:
                    self.corrections += 1
                self.queue.popleft()
                continue
            rest = want - done
            if lateral and c != gc and (d == R) == (gc > c):
                rest = min(rest, abs(gc - c))          # never past the goal column
                if rest == 0:
                    self.queue.popleft()
                    continue
            if d == B:
                rest = min(rest, free) if free < far else rest
            return self._issue(Move(d, self._reach(rest, free, far, 0)))
        self.mode = 'search'                       # plan done: approach the goal (P)
        return None

    def _back_off(self, reading: SensorReading, seg, side, side_len) -> Move | None:
        """
        Return a backward move to where the plan's next side move is open, or None.

        A forward plan move ends where the sensor shows the next side move blocked nearer
        than its stored length (and nearer than the far loop's reach): the obstacle came
        toward the robot (a shifted or moved look-alike), so the forward move was d - Delta
        too long (eq. 2). Back in Delta steps over walked cells while the side stays
        blocked, at most back_off cells; if it never opens, forward
        again to where the move ended and the plan goes on as before (None from then on).
        """
        p, far = self.params, reading.far_range
        want = min(side_len, far)
        back = self._backing
        if back is None or back[0] is not seg:
            if want < 2 or reading.free(side) >= want:
                return None
            back = self._backing = [seg, 0, False]
        if back[2]:
            return None
        if reading.free(side) >= want:
            return None                             # open here: the side move goes on
        behind = (self.pos[0] + 1, self.pos[1])
        if (back[1] >= p['back_off'] or reading.free_back == 0 or behind not in self.walked):
            back[2] = True                          # never opened: forward to where it was
            seg[2] -= back[1]
            return None
        return self._step_back(reading, back, p['back_off'])   # d(t+1) < d: it is nearer

    def _side_back_off(self, reading: SensorReading, seg) -> Move | None:
        """
        Return a backward move to where a plan's side move cut at contact is open, or None.

        A side move of a recalled plan, before a forward one, stopped at contact short of its
        stored length d with the way ahead open: the wall it was to pass reaches lower than
        when the plan was learnt (a cup or an L shifted or moved toward the robot), so the
        forward move from here would run up the inside of the structure. Back in Delta steps
        over cells the sensor shows free while that side stays blocked, at most side_back_off
        cells, and go on with the side move's rest where it opens (eq. 2: the forward move
        before it was d - Delta too long; the next forward move gets the cells backed,
        d + Delta). If it never opens, the backed cells go to the next forward move too and
        the plan goes on as before (None).
        """
        p = self.params
        back = self._side_backing
        if back is None or back[0] is not seg:
            back = self._side_backing = [seg, 0, False]
        if back[2]:
            return None
        if reading.free(seg[0]) > 0:
            self._pay_back(back)                    # open: the forward move gets them back
            return None
        if back[1] >= p['side_back_off'] or reading.free_back == 0:
            back[2] = True                          # never opened: on as before
            self._pay_back(back)
            return None
        return self._step_back(reading, back, p['side_back_off'])   # the wall reaches lower

    def _step_back(self, reading: SensorReading, back, limit: int) -> Move:
        """Back one Delta step (at most `limit` cells in all), a correction d(t+1) < d (eq. 2)."""
        step = min(self.params['delta'], reading.free_back, limit - back[1])
        back[1] += step
        self.corrections += 1
        self.pending = 'back_off'
        return Move(B, step)

    def _pay_back(self, back) -> None:
        """Give the cells a side back-off backed to the plan's next (forward) move."""
        if back[1] and len(self.queue) > 1 and self.queue[1][0] == F:
            self.queue[1][1] += back[1]
        back[1] = 0

    # --- shortcuts the sensor shows while a plan is followed (issue 16) ------
    def _plan_ahead(self) -> dict:
        """
        Return the cells the rest of the plan passes as its stored lengths lay them out.

        {cell: (plan cells from here to it, index in the queue of the move that reaches it,
        cells of that move left after it)}, up to shortcut_reach cells ahead; the goal too
        (after the plan's end, the rest of the way to it counted as Manhattan steps).
        """
        reach = self.params['shortcut_reach']
        cells, (r, c), k = {}, self.pos, 0
        for i, seg in enumerate(self.queue):
            n = max(0, seg[1] - seg[2]) if i == 0 else seg[1]
            dr, dc = seg[0].delta
            for j in range(1, n + 1):
                k, r, c = k + 1, r + dr, c + dc
                if k > reach:
                    return cells
                cells.setdefault((r, c), (k, i, n - j))
        k += abs(self.goal[0] - r) + abs(self.goal[1] - c)
        if k <= reach:
            cells.setdefault(self.goal, (k, len(self.queue), 0))
        return cells

    def _shortcut_ahead(self) -> bool:
        """
        Tell whether a point of _plan_ahead may give _shortcut_move a shortcut (False: none).

        No way is shorter than the Manhattan distance h from here, so a point k plan cells
        ahead gives one only if k - h >= 2 and this episode sensed it free. Along a plan
        move k - h never shrinks (+0 a cell away from here, +2 toward it), so each move's
        cells before it reaches 2 are skipped by bisection, not looked at one by one.
        """
        reach = self.params['shortcut_reach']
        free, blocked = self._sensed_free(), self.known_blocked
        r0, c0 = self.pos
        r, c, k = r0, c0, 0
        for i, seg in enumerate(self.queue):
            whole = max(0, seg[1] - seg[2] if i == 0 else seg[1])   # as _plan_ahead lays out
            n = min(whole, reach - k)            # _plan_ahead stops at `reach` cells
            dr, dc = seg[0].delta
            if n > 0 and k + n - abs(r + dr * n - r0) - abs(c + dc * n - c0) >= 2:
                lo, hi = 1, n                    # the move's first cell with k - h >= 2
                while lo < hi:
                    mid = (lo + hi) // 2
                    if k + mid - abs(r + dr * mid - r0) - abs(c + dc * mid - c0) >= 2:
                        hi = mid
                    else:
                        lo = mid + 1
                for j in range(lo, n + 1):
                    cell = (r + dr * j, c + dc * j)
                    if cell in free and cell not in blocked:
                        return True
            if n < whole:
                return False
            r, c, k = r + dr * n, c + dc * n, k + n
        goal = self.goal
        k += abs(goal[0] - r) + abs(goal[1] - c)        # the goal after the plan's end
        return (k <= reach and k - abs(goal[0] - r0) - abs(goal[1] - c0) >= 2
                and goal in free and goal not in blocked)

    def _sensed_free(self) -> set:
        """
        Return the cells a shortcut may go over: sensed free in this episode.

        While the plan goes as learnt (_follow_as_learnt: the sensing agrees with the memory
        of the structure so far) also the cells sensed free there before, the robot's own
        experience: the plan is the shortest over what the first episode sensed, and with
        what this one senses a shorter way can open. A cell sensed otherwise ends the as
        learnt following, and with it this.
        """
        return self.known_free | self.plan_cells if self.literal else self.known_free

    def _shortcut_move(self, reading: SensorReading) -> Move | None:
        """
        Return a move of a shortcut to a later point of the recalled plan, or None.

        The rest of the plan laid out by its stored lengths (_plan_ahead); a later point of
        it that this episode sensed free and that a way over cells sensed free in this
        episode (the far sensor loop's, never an unsensed one) reaches in at least two cells
        fewer than the plan is taken ('an earlier turn where the far sensor loop shows free
        space', a side move the sensing shows needless); the plan goes on from that point.
        A shortcut the sensor shows blocked (another world) goes back to where it began and
        the plan goes on from there as it was; no more shortcuts in that episode.
        """
        if self._short is not None:
            way, target, backup = self._short
            if self.pos == target:
                self._short = None
                if backup is None:
                    return None                     # back where the shortcut began
            else:
                move = self._way_step(way, reading) if self.pos in way else None
                if move is not None:
                    return move
                self._shortcut_blocked = True       # blocked: back to the plan
                self._short = None
                if backup is None:
                    return None
                self.queue = backup
                back = self._way_back(way)
                if back is None:
                    return None
                self._short = (back[0], back[1], None)
                return self._way_step(back[0], reading)
        if self._shortcut_blocked or not self._shortcut_ahead():
            return None
        ahead = self._plan_ahead()
        free = self._sensed_free()
        blocked = self.known_blocked
        ahead = {cell: v for cell, v in ahead.items() if cell in free and cell not in blocked}
        if not ahead:
            return None
        depth = max(k for k, _, _ in ahead.values()) - 2
        dist, q = {self.pos: 0}, deque([self.pos])
        while q:
            cur = q.popleft()
            k = dist[cur] + 1
            if k > depth:
                break
            for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
                nb = (cur[0] + dr, cur[1] + dc)
                if nb in free and nb not in dist and nb not in blocked:
                    dist[nb] = k
                    q.append(nb)
        gains = [(k - dist[cell], k, cell) for cell, (k, _, _) in ahead.items() if cell in dist]
        gain, _, best = max(gains, default=(0, 0, None))
        if gain < 2:                                # a way no shorter than the plan
            return None
        _, i, left = ahead[best]
        way = self._way_to(best, dist)
        backup = deque(list(seg) for seg in self.queue)
        rest = list(self.queue)[i + 1:]
        if i < len(self.queue) and left:
            rest.insert(0, [self.queue[i][0], left, 0, None])
        self.queue = deque(rest)
        self._short = (way, best, backup)
        self.shortcuts += 1
        self.corrections += 1                      # d(t+1) = f(s(t+1)): the sensor's way
        self.explored = True
        return self._way_step(way, reading)

    def _way_to(self, target, dist: dict) -> dict:
        """Return {cell: next cell} of a shortest way from here to target over `dist`'s cells."""
        back, cur, step = {}, target, None
        while cur != self.pos:                      # from the target back, fewest turns
            want = dist[cur] - 1
            options = [(cur[0] + a, cur[1] + b) for a, b in ((-1, 0), (1, 0), (0, -1), (0, 1))]
            if step is not None:
                options.insert(0, (cur[0] + step[0], cur[1] + step[1]))
            nb = next(o for o in options if dist.get(o) == want)
            step = (nb[0] - cur[0], nb[1] - cur[1])
            back[nb] = cur
            cur = nb
        return back

    def _way_back(self, way: dict) -> tuple | None:
        """Return ({cell: next cell} from here back to where `way` began, that cell), or None."""
        prev = {nxt: cur for cur, nxt in way.items()}
        if self.pos not in prev:
            return None
        back, cur = {}, self.pos
        while cur in prev:
            back[cur] = prev[cur]
            cur = prev[cur]
        return back, cur

    def _way_step(self, way: dict, reading: SensorReading) -> Move | None:
        """One straight move along `way` over as many cells as it goes straight and is free."""
        nxt = way.get(self.pos)
        if nxt is None:
            return None
        d = _BY_DELTA[(nxt[0] - self.pos[0], nxt[1] - self.pos[1])]
        n, cur = 0, self.pos
        while n < reading.free(d) and way.get(cur) == (cur[0] + d.delta[0], cur[1] + d.delta[1]):
            cur, n = way[cur], n + 1
        return Move(d, n) if n else None

    def _replay_move(self, reading: SensorReading) -> Move | None:
        """
        Replay the stored moves with their stored lengths (length_learning off).

        length_learning off: the stored moves with their stored lengths d, no sensor
        correction; a move the sensor shows blocked hands over to the search.
        """
        while self.queue:
            d, want, done = self.queue[0][0], self.queue[0][1], self.queue[0][2]
            if done >= want:
                self.queue.popleft()
                continue
            if reading.free(d) == 0:
                return self._fail_plan('a stored move is blocked (no length learning)')
            return self._issue(Move(d, want - done))
        self.mode = 'search'
        return None

    @staticmethod
    def _reach(rest: int, free: int, far: int, tol: int) -> int:
        """
        Return the cells to move toward a stored length.

        Cells to move toward a stored length `rest`: to contact when the obstacle is in
        sight, else the stored length (less `tol`, never less than what is seen).
        """
        if free < far:
            return max(1, min(rest, free))
        return max(1, min(rest, far), rest - tol)

    def _issue(self, move: Move) -> Move:
        self.pending = 'plan'
        return move

    def _reverse_plan(self) -> bool:
        """
        Try the mirrored plan once when the chosen side stays blocked.

        The side the plan chose stays blocked: try the mirrored plan once (the paper's
        'opposite direction'): back along this move and on to the other side.
        """
        if self.reversed:
            return False
        self.reversed = True
        self.corrections += 1
        seg = self.queue[0]
        seg[0] = seg[0].opposite
        seg[2] = -seg[2]                            # first come back to where the move began
        for item in list(self.queue)[1:]:
            if item[0] in (L, R):
                item[0] = item[0].opposite
        return True

    def _mirror_shut(self, seg) -> bool:
        """
        Tell whether the mirrored side is shut where this side move began (a pocket).

        `pocket_replan` (issue 16): the robot sensed an obstacle on the other side of the
        move's first cell, within that many cells it knows free: the mirror (the paper's
        opposite direction) would only lead into that wall. A cell off the map's low edge
        does not count (a map edge is no pocket's wall).
        """
        return self._wall_behind(seg, self.known_blocked, through_unknown=False)

    def _recalled_shut(self, seg) -> bool:
        """
        Tell whether the recalled obstacles shut the mirrored side of a side move (a pocket).

        `replan_memory` (issue 16): as _mirror_shut, but with the obstacles recalled from
        this class's memory (_replan_blocked) and through cells not sensed yet: from the
        cell where the move began, the other way along its row, an obstacle sensed or
        recalled within `pocket_replan` cells. False when nothing is recalled.
        """
        both = self._replan_blocked()
        if both is self.known_blocked:
            return False
        return self._wall_behind(seg, both, through_unknown=True)

    def _wall_behind(self, seg, blocked, through_unknown: bool) -> bool:
        """
        Tell whether `blocked` holds a cell the other way from where side move `seg` began.

        Within `pocket_replan` cells; `through_unknown`: also across cells not sensed free
        (else the walk ends at the first). A cell off the map's low edge is no pocket's wall.
        """
        d, done = seg[0], seg[2]
        dr, dc = d.delta
        cell = (self.pos[0] - dr * done, self.pos[1] - dc * done)
        for _ in range(self.params['pocket_replan']):
            cell = (cell[0] - dr, cell[1] - dc)
            if cell in blocked:
                return min(cell) >= 0
            if not through_unknown and cell not in self.known_free:
                return False
        return False

    def _fail_plan(self, reason: str, replan: bool = False) -> None:
        """
        Leave a recalled plan that failed, for the search or the replanning.

        With replan_after_failure (issue 16) the way on is the goal-directed replanning
        over what this robot sensed (_replan_move), not the paper's search (steps 0-3): on
        a look-alike world the plan fails deep in the structure (a cup moved by rows the
        view does not show), where the search's random side moves cost most. The episode
        counts as searched (a fallback, not solved from experience). `replan`: this
        failure hands over to the replanning whatever replan_after_failure says (a pocket,
        `pocket_replan`); so does a failure where obstacles of the class are recalled
        (`replan_memory`, _replan_blocked): the replanning then knows them.
        """
        self._fall_back(reason)
        self.plan_failed = True
        self.mode = 'search'
        if (replan or self.params['replan_after_failure']
                or self._replan_blocked() is not self.known_blocked):
            self.mode, self.replanned, self.searched = 'replan', True, True
        self.queue.clear()
        return None

    # --- the paper's search around the programmed path P ---------------------
    def _approach(self, reading: SensorReading) -> tuple[Move | None, bool]:
        """P: the straight approach to the goal; (next move of P, obstacle B on P)."""
        (r, c), (gr, gc) = self.pos, self.goal
        behind = self.block_row is None or r < self.block_row   # the obstacle is behind
        if c != gc and (behind or r == gr):
            lat = R if gc > c else L
            reach = min(abs(gc - c), reading.free(lat))
            sign = 1 if lat == R else -1
            # return to P once the obstacle is behind: land where nothing known is ahead
            for k in range(reach, 0, -1):
                if r == gr or not self._known_ahead(c + sign * k):
                    return Move(lat, k), False
            if r == gr:
                return Move(lat, max(1, abs(gc - c))), True
        if r == gr:
            return None, False
        vert = F if gr < r else B
        free = reading.free(vert)
        blocked = free == 0 or (self.params['memory'] and vert == F and self._known_ahead(c))
        return Move(vert, max(1, min(abs(gr - r), free))), blocked

    def _search_move(self, reading: SensorReading) -> Move | None:
        path_move, path_blocked = self._approach(reading)
        front = reading.front or (self.params['memory'] and self._known_ahead(self.pos[1]))
        s = Situation(
            at_goal=self.pos == self.goal,
            path_move=path_move,
            path_blocked=path_blocked,
            front=front,
            left=reading.left,
            right=reading.right,
            back=reading.back,
            free_front=0 if front else reading.free_front,
            free_left=reading.free_left,
            free_right=reading.free_right,
            free_back=reading.free_back,
            forward_limit=max(0, self.pos[0] - self.goal[0]),
        )
        if front and path_blocked and self.used_plan and not self.plan_failed and self._reanchor():
            self.mode = 'plan'
            move = self._plan_move(reading)
            if move is not None:
                return move
        prefer = None
        if (self.params['search_view_side'] and not self.strategy.active
                and self.view_robot is not None and self._raw_view is not None):
            prefer = shorter_side(self._view_rows(), self._view_cell())
        decision = self.strategy.step(s, self.rng, prefer)
        if decision.branch in ('avoid', 'reverse', 'larger', 'backward'):
            if self.used_plan:
                self._fall_back("an obstacle after the plan's last move")
            elif self.fallback_reason is None and not self.segments:
                self.fallback_reason = ('a new class: no plan yet' if self.recognition is not None
                                        and self.recognition.new_class
                                        else 'no stored plan for the class')
            self.searched = True
            if decision.branch != 'backward':
                self.block_row = self._obstacle_row_ahead()
        self.pending = decision.branch
        return decision.move

    # --- last resort: goal-directed replanning on the robot's own memory -----
    def learnt_h(self) -> dict:
        """Return the replanning's learnt h of this episode, {cell: h} (Adaptive A*, _a_star)."""
        return self._frame.learnt_h() if self._frame is not None else dict(self._learnt)

    def replan_way(self) -> tuple[dict, dict] | None:
        """Return the replanning's kept way, ({cell: next cell}, {cell: steps}), or None."""
        if self._frame is not None:
            return self._frame.way()
        return None if self._field is None else (dict(self._field[1]), dict(self._field[2]))

    def _replan_move_compiled(self, reading: SensorReading, blocked) -> Move | None:
        """
        Return _replan_move's move, computed by core.replan (the same searches and ways).

        `blocked`: the cells the replanning takes as blocked (_replan_blocked). A new frame
        where _replan_move would start its way and learnt h anew: at the episode's first
        replanning, and where replan_memory replaced those cells (_field reset, another
        set). `_field` is a token that changes where _replan_move's cache would (the way
        checked against newly known obstacles, or searched again), so the cache stays
        observable.
        """
        frame = self._frame
        if frame is None or self._field is None or frame.blocked is not blocked:
            frame = self._frame = SearchFrame()
            frame.blocked = blocked
        d, n, searches = frame.move(self.pos, self.goal, self.start, blocked, reading)
        if d < 0 and not frame.meta[3] and blocked is not self.known_blocked:
            return self._replan_without_recalled(reading)
        token = (len(blocked), searches)
        if self._field != token:
            self._field = token
        if d < 0:
            return None
        return self._replan_issue(_DIRECTIONS[d], n, blocked)

    def _replan_move(self, reading: SensorReading) -> Move | None:
        """
        Return the first move of a shortest path to the goal (replanning).

        Shortest path to the goal through cells not known blocked (unknown = free),
        inside the box of the known obstacles, the goal and the robot plus a margin (the
        margin ring is free, so no path round the outside is shorter); first straight
        segment. The way comes from an A* search from the robot (Manhattan heuristic,
        _a_star), so its cost grows with the way and its detour, not with the box.
        The way is kept while the robot is on it and no newly known obstacle lies on it
        (blocked cells only get added, so it is still a shortest one). When one does, the
        part of the way past the last such obstacle is still a shortest way from each of its
        cells, so the new search ends where it meets that part. The way ({cell: next cell},
        {cell: steps to the goal}, from the cell its search began at) is kept in place: a
        rebuild drops the cells up to the last new obstacle and links the new part in front
        of the rest, so its bookkeeping is the cells that change, not the whole way.
        """
        if (not self._view_known and self._start_view is not None
                and self._start_span is not None and self.params['replan_view']):
            # the obstacles the structure view showed ahead from the start are known to the
            # replanning (sensed, as the far loop's; issue 16)
            self._view_known = True
            self.known_blocked.update(self._start_view_cells()[1])
        blocked = self._replan_blocked()
        if self._compiled:                  # the same steps compiled (core.replan)
            return self._replan_move_compiled(reading, blocked)
        pos, goal = self.pos, self.goal
        cache = self._field             # (blocked cells checked, way, rest, the way's first cell)
        tail = old_way = head = None
        if cache is not None and cache[0] != len(blocked) and pos in cache[1]:
            way, rest = cache[1], cache[2]
            # only cells learnt blocked since the last check can lie on the way, and the
            # way's cells behind the robot were walked (free), so any of them lies ahead
            hits = [rest[cell] for cell in blocked.order[cache[0]:] if cell in way]
            if not hits:
                cache = self._field = (len(blocked), way, rest, cache[3])
            else:
                here = rest[pos]
                cut = min([d for d in hits if d <= here], default=here)
                cur = cache[3]
                while cur is not None and rest[cur] >= cut:    # up to the last obstacle
                    nxt = way.pop(cur)
                    del rest[cur]
                    cur = nxt
                tail, old_way, head = rest, way, cur
                cache = self._field = None
        if cache is None or cache[0] != len(blocked) or pos not in cache[1]:
            if tail is None:
                tail, old_way, head = {goal: 0}, {goal: None}, goal
            rows = [goal[0], pos[0], self.start[0]]
            cols = [goal[1], pos[1], self.start[1]]
            if blocked:
                rows += blocked.bounds[:2]
                cols += blocked.bounds[2:]
            inside = _Box(min(rows) - 1, max(rows) + 1, min(cols) - 1, max(cols) + 1)
            found = _a_star(pos, tail, blocked, inside, goal, self._learnt)
            if found is None and blocked is not self.known_blocked:
                return self._replan_without_recalled(reading)
            way, rest = ({}, {}) if found is None else _link_way(
                pos, found[0], found[1], None, head, old_way, tail, self._learnt)
            cache = self._field = (len(blocked), way, rest, pos)
        nxt_of = cache[1]
        if pos not in nxt_of:
            return None
        nxt = nxt_of[pos]
        if nxt is None:
            return None
        step = (nxt[0] - pos[0], nxt[1] - pos[1])
        d = _BY_DELTA[step]
        limit = reading.free(d)
        n, cur = 0, pos
        while n < limit:
            ahead = nxt_of.get(cur)
            if ahead is None or (ahead[0] - cur[0], ahead[1] - cur[1]) != step:
                break
            cur, n = ahead, n + 1
        return self._replan_issue(d, n, blocked)

    def _replan_issue(self, d: Direction, n: int, blocked) -> Move:
        """Return the replanning's move of n cells toward d (either search), marked as such."""
        if self._new_replan and blocked and not self.searched:
            self.searched = True            # an obstacle to go round, with no plan for it
            self.fallback_reason = ('a new class: no plan yet' if self.recognition is not None
                                    and self.recognition.new_class
                                    else 'no stored plan for the class')
        self.pending = 'replan'
        return Move(d, max(1, n))

    def _replan_blocked(self):
        """
        Return the cells the replanning takes as blocked: sensed, and recalled (issue 16).

        `replan_memory`: on a look-alike world a recalled plan fails deep in its structure
        (a cup shifted or moved by rows the view does not show), and the replanning, which
        takes every unknown cell as free, then feels its way along the inside. The robot
        has sensed this structure's shape before, on the structures of the same class it
        met (its memory, never the map): those obstacles, moved to where they match the
        obstacles sensed in this episode (_recall_obstacles), are known to the replanning
        from then on, until the sensor shows one of them free (then it goes on without).
        """
        known = self.known_blocked
        if (not self.params['replan_memory'] or self.plan is None or self.recognition is None):
            return known
        rec = self._recalled
        if rec is not None and not rec[0].isdisjoint(self.known_free):
            self._drop_recalled()               # sensed free: not where it was recalled
            rec = None
        if rec is None:
            if len(known.order) <= self._recall_at:
                return known                    # nothing new sensed to match
            self._recall_at = len(known.order)
            cells = self._recall_obstacles()
            if not cells:
                return known
            both = BlockedCells(known.order)
            both.update(cells)
            rec = self._recalled = [cells, both, len(known.order)]
            self._field, self._learnt = None, {}
        both = rec[1]
        both.update(known.order[rec[2]:])       # what was sensed since
        rec[2] = len(known.order)
        return both

    def replanning_blocked(self) -> set:
        """Return the cells the replanning takes as blocked now: sensed, and any recalled."""
        return self.known_blocked if self._recalled is None else self._recalled[1]

    def _replan_without_recalled(self, reading: SensorReading) -> Move | None:
        """Replan as if nothing was recalled: the recalled obstacles shut every way."""
        self._drop_recalled()
        self._recall_at = 1 << 30               # not again in this episode
        return self._replan_move(reading)

    def _drop_recalled(self) -> None:
        """Go on without the recalled obstacles (a way as if they were never recalled)."""
        self._recalled = None
        self._field, self._learnt = None, {}    # fewer obstacles: h learnt may be too high

    def _recall_obstacles(self) -> frozenset:
        """
        Return the remembered obstacles of this class, moved to match this episode's.

        Each remembered structure of the recognised class votes, for every pair of an
        obstacle cell sensed in this episode and one sensed there (relative to its start),
        for the move that puts one on the other; the move with the most votes (at least
        `replan_memory`) whose matched obstacles lie on no cell sensed free here wins, and
        the remembered obstacles connected to a matched cell (the same obstacle, not the
        clutter of another world) are recalled there, less the cells sensed free.
        """
        cid = self.recognition.class_id
        sensed = [cell for cell in self.known_blocked.order if min(cell) >= 0]
        free, least = self.known_free, self.params['replan_memory']
        best = (least - 1, frozenset())
        sr, sc = self.start
        for shape in reversed(self.shapes.get(cid, ())):     # the latest first
            votes: dict = {}
            for (r, c) in sensed:
                for (mr, mc) in shape:
                    o = (r - mr - sr, c - mc - sc)
                    votes[o] = votes.get(o, 0) + 1
            for o, n in sorted(votes.items(), key=lambda kv: (-kv[1], kv[0]))[:8]:
                if n <= best[0]:
                    break
                moved = {(mr + sr + o[0], mc + sc + o[1]) for mr, mc in shape}
                keep = _connected([cell for cell in sensed if cell in moved], moved)
                if keep.isdisjoint(free):
                    best = (n, keep)
                    break
        return frozenset(best[1] - self.known_blocked)


def _connected(seeds, cells: set) -> set:
    """Return the cells of `cells` connected (8 cells round) to one of `seeds`."""
    keep, todo = set(seeds), list(seeds)
    while todo:
        r, c = todo.pop()
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                nb = (r + dr, c + dc)
                if nb in cells and nb not in keep:
                    keep.add(nb)
                    todo.append(nb)
    return keep


def _a_star(pos, tail, blocked, inside, goal, learnt=None) -> tuple | None:
    """
    Run Adaptive A* from `pos` to the tail of a known shortest way.

    A* from `pos` on the 4-connected cells of `inside` not in `blocked`, to the first
    cell of `tail` ({cell: its exact distance to the goal along a known free shortest way};
    at least the goal itself, 0). h is `learnt` where it has a value, else the Manhattan
    distance to the goal; `learnt` holds the exact distance on every tail cell and lower
    bounds elsewhere, so h is admissible and the way found is a shortest one.
    Adaptive A* (Koenig and Likhachev 2005): after the search every expanded cell s gets
    learnt[s] = C* - g(s), with C* the way's length: still a lower bound of its distance to
    the goal (the goal does not move and known blocked cells only get added, so distances
    only grow) and larger than Manhattan, so the next search from a little further on does
    not expand again the cells along the known wall it expanded before. The heuristic stays
    consistent (so a cell is rarely expanded twice); a cell whose g improves is expanded
    again all the same, so the search is exact with any admissible h. Ties of f go first
    to a cell without a learnt h (along a wall the learnt h of the known part ties it with
    the way round the wall's end: expanding it again finds nothing), then to the larger g,
    then to the first pushed, sideways before up and down; a tail cell generated at the
    least f ends the search at once (no way is shorter), and a child whose key would be
    the heap's least is expanded without a push and pop. Returns (the tail cell
    reached, {cell: steps from the robot}, the expanded cells), None if the goal is
    unreachable. Without `learnt` it is the plain A* with the Manhattan h. The heap holds
    one int per entry, f, then the learnt-h bit, then the max g less g, then the push
    count, in bit fields (the order of the (f, learnt, -g, push count) tuples, compared
    faster).
    """
    if learnt is None:
        learnt = {}                         # plain A* (Manhattan h), nothing kept
    else:
        found = _descend(pos, tail, blocked, inside, goal, learnt)
        if found is not None:
            return found
    gr, gc = goal
    r0, r1, c0, c1 = inside.r0, inside.r1, inside.c0, inside.c1
    g_of = {pos: 0}
    expanded = set()
    pushed = [pos]                          # pushed[k]: the cell of the k-th push
    h0 = learnt.get(pos, abs(pos[0] - gr) + abs(pos[1] - gc))
    heap = [(h0 << _F_SHIFT) | (_G_MAX << _SEQ_BITS)]
    pop, push, add, seen, known = heappop, heappush, expanded.add, g_of.get, learnt.get
    nxt = None                              # a child popped next anyway: expanded at once
    while nxt is not None or heap:
        if nxt is None:
            key = pop(heap)
            cur = pushed[key & _SEQ_MASK]
            g = _G_MAX - ((key >> _SEQ_BITS) & _G_MASK)
            if g != g_of[cur]:
                continue                    # a stale entry: the cell was reached shorter
            f_cur = key >> _F_SHIFT
        else:
            cur, nxt, g = nxt, None, g + 1
        if cur in tail:
            return _learn(cur, g + tail[cur], g_of, expanded, learnt)
        add(cur)
        g1 = g + 1
        g_key = (_G_MAX - g1) << _SEQ_BITS
        cr, cc = cur
        for nb in ((cr, cc - 1), (cr, cc + 1), (cr - 1, cc), (cr + 1, cc)):
            if g1 < seen(nb, g1 + 1) and nb not in blocked:
                nr, nc = nb
                if r0 <= nr <= r1 and c0 <= nc <= c1:
                    g_of[nb] = g1
                    h = known(nb)
                    if h is None:
                        f = g1 + abs(nr - gr) + abs(nc - gc)
                        if f == f_cur and nxt is None:
                            nxt = nb        # the least key: f_cur, no learnt h, largest g
                            continue
                        push(heap, (f << _F_SHIFT) | g_key | len(pushed))
                    else:
                        f = g1 + h
                        if f == f_cur and nb in tail:   # no way is shorter than f_cur
                            return _learn(nb, f, g_of, expanded, learnt)
                        push(heap, (f << _F_SHIFT) | _LEARNT | g_key | len(pushed))
                    pushed.append(nb)
    return None


def _descend(pos, tail, blocked, inside, goal, learnt) -> tuple | None:
    """
    Return a way from `pos` to the tail as long as the lower bound h(pos), or None.

    The search's shortcut where h is tight: from the robot, step to a neighbour (not known
    blocked, inside the box) whose h is one less, the last step's direction first, else
    left, right, up, down (A*'s order), until a tail cell is reached. Its length is then
    h(pos) (h on the tail is the exact distance), no way can be shorter than a lower bound,
    so it is a shortest way, found without a heap (the first search of an episode, straight
    to the goal, is one). None as soon as no neighbour descends: A* then searches. Returns
    what _a_star does: (the tail cell reached, {cell: steps from the robot}, its cells).
    """
    gr, gc = goal
    r0, r1, c0, c1 = inside.r0, inside.r1, inside.c0, inside.c1
    known = learnt.get
    cur, h, g_of, step = pos, known(pos, abs(pos[0] - gr) + abs(pos[1] - gc)), {pos: 0}, None
    g = 0
    while cur not in tail:
        cr, cc = cur
        options = ((0, -1), (0, 1), (-1, 0), (1, 0))
        if step is not None:
            options = (step,) + options
        for dr, dc in options:
            nr, nc = cr + dr, cc + dc
            nb = (nr, nc)
            if (known(nb, abs(nr - gr) + abs(nc - gc)) == h - 1 and r0 <= nr <= r1
                    and c0 <= nc <= c1 and nb not in blocked):
                break
        else:
            return None
        g += 1
        h -= 1
        g_of[nb] = g
        cur, step = nb, (dr, dc)
    return cur, g_of, g_of.keys()


def _learn(end, c_star, g_of, expanded, learnt) -> tuple:
    """Adaptive A*'s update, h(s) := C* - g(s) for the expanded cells; _a_star's result."""
    for cell in expanded:
        learnt[cell] = c_star - g_of[cell]
    expanded.add(end)
    return end, g_of, expanded


_SEQ_BITS = 40                              # push counts and g below 2**40
_SEQ_MASK = _G_MASK = _G_MAX = (1 << _SEQ_BITS) - 1
_LEARNT = 1 << (2 * _SEQ_BITS)              # the bit of a cell with a learnt h (ties: last)
_F_SHIFT = 2 * _SEQ_BITS + 1


def _link_way(pos, end, g_of, closed, head, way, rest,
              learnt=None) -> tuple[dict, dict]:
    """
    Link the shortest way from the robot to `end` with the fewest turns in front of the rest.

    The way from the robot to `end` (a cell of the kept way: `way`, {cell: next cell},
    and `rest`, {cell: steps to the goal}, from `head` to the goal) back through `closed`
    cells (None: any searched cell, as each g is the length of a way from the robot) whose
    distance from the robot falls by one per step (a shortest way), keeping the direction
    of the last step where it can (fewest turns, so fewest moves), else the first of up,
    down, left, right; then on along the kept way from `end` to the goal, whose cells
    before `end` are dropped. The new cells' exact distances go into `learnt` (the search's
    h on the way, _a_star). Returns the updated (way, rest).
    """
    cur = head
    while cur != end:
        nxt = way.pop(cur)
        del rest[cur]
        cur = nxt
    if learnt is None:
        learnt = {}
    cur, dr, dc = end, None, None
    g_at = g_of.get if closed is None else partial(_closed_g, g_of, closed)
    while cur != pos:
        want = g_of[cur] - 1
        cr, cc = cur
        nb = None if dr is None else (cr + dr, cc + dc)
        if nb is None or g_at(nb) != want:          # not straight on: the first that fits
            for nb in ((cr - 1, cc), (cr + 1, cc), (cr, cc - 1), (cr, cc + 1)):
                if g_at(nb) == want:
                    break
            dr, dc = nb[0] - cr, nb[1] - cc
        way[nb] = cur
        rest[nb] = learnt[nb] = rest[cur] + 1
        cur = nb
    return way, rest


def _closed_g(g_of, closed, cell):
    """Return g of a closed cell, else None (_link_way through closed cells only)."""
    return g_of[cell] if cell in closed else None


class BlockedCells(set):
    """
    The cells the planner knows blocked: a set that also keeps each column's rows sorted.

    Blocked cells are only ever learnt, never forgotten, so `add` keeps the per-column
    sorted rows (`rows_of`) in step: "is a remembered obstacle in this column between the
    robot and the goal row" is a bisection, not a scan of every row in between; and the
    learning order (`order`): replanning checks only the cells learnt since its last look.
    """

    __slots__ = ('rows_of', 'order', 'bounds')

    def __init__(self, cells=()):
        super().__init__()
        self.rows_of: dict[int, list[int]] = {}
        self.order: list = []                   # the cells in the order they were learnt
        self.bounds: list | None = None         # [least row, greatest row, least col, greatest]
        for cell in cells:
            self.add(cell)

    def add(self, cell) -> None:
        if cell not in self:
            set.add(self, cell)
            self.order.append(cell)
            r, c = cell
            insort(self.rows_of.setdefault(c, []), r)
            b = self.bounds
            if b is None:
                self.bounds = [r, r, c, c]
            else:
                if r < b[0]:
                    b[0] = r
                elif r > b[1]:
                    b[1] = r
                if c < b[2]:
                    b[2] = c
                elif c > b[3]:
                    b[3] = c

    def rows_range(self) -> tuple[int, int]:
        """Return the least and the greatest row of a known blocked cell (some must be known)."""
        return self.bounds[0], self.bounds[1]

    def update(self, *others) -> None:
        for cells in others:
            for cell in cells:
                self.add(cell)

    def __ior__(self, other):
        self.update(other)
        return self

    def _forget(self, *_):
        raise TypeError('known blocked cells are never forgotten')

    discard = remove = pop = clear = __isub__ = __iand__ = __ixor__ = _forget
    difference_update = intersection_update = symmetric_difference_update = _forget


class _Box:
    """Inclusive row/column bounds; `cell in box`."""

    __slots__ = ('r0', 'r1', 'c0', 'c1')

    def __init__(self, r0: int, r1: int, c0: int, c1: int):
        self.r0, self.r1, self.c0, self.c1 = r0, r1, c0, c1

    def __contains__(self, cell) -> bool:
        return self.r0 <= cell[0] <= self.r1 and self.c0 <= cell[1] <= self.c1


_BY_DELTA = {d.delta: d for d in Direction}
_DIRECTIONS = tuple(Direction)


_MEMORY_SIZE = 256   # structures a planner remembers (the oldest is dropped)
_SAME_WORLD = 0.8    # share of an episode's sensed obstacles known there before: one world
_SHAPES = 8          # episodes of one class whose obstacles are kept (replan_memory)
_TRIES = 3           # failed tries on one structure after which the robot stops trying


@dataclass
class _Memory:
    """What one robot sensed on one structure, in the frame of `origin` (a start)."""

    origin: tuple
    blocked: set                              # cells sensed blocked there
    free: set                                 # cells sensed free there
    walk: set = field(default_factory=set)    # the cells of its best walk there
    length: int = 0                           # that walk's length
    failed: int = 0                           # tries that found no shorter way
    cut: int = 0                              # tries in a row stopped by their budget
    unstable: bool = False                    # an episode sensed a cell otherwise than before
    confirmed: bool = False                   # an episode sensed the obstacles remembered
    pocket_failed: bool = False               # an earlier turn past a pocket was blocked there


def _shift(cells: set, dr: int, dc: int) -> set:
    """Return `cells` moved by (dr, dc): the same set when that is no move."""
    return cells if not (dr or dc) else {(r + dr, c + dc) for r, c in cells}


def _memory_key(recognition, view, start, goal):
    """Class, structure view and goal offset: one structure as the robot meets it (or None)."""
    if recognition is None or view is None or recognition.class_id < 0:
        return None
    v = np.ascontiguousarray(np.asarray(view, dtype=np.uint8))
    return (int(recognition.class_id), v.shape, v.tobytes(),
            int(goal[0]) - int(start[0]), int(goal[1]) - int(start[1]))


def _distances_to(goal, cells: set) -> dict:
    """Return the steps from each cell of `cells` to the goal over `cells` (breadth first)."""
    if goal not in cells:
        return {}
    dist, q = {goal: 0}, deque([goal])
    while q:
        cur = q.popleft()
        k = dist[cur] + 1
        for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            nb = (cur[0] + dr, cur[1] + dc)
            if nb in cells and nb not in dist:
                dist[nb] = k
                q.append(nb)
    return dist


def _view_cells(view, robot, start, goal, span) -> tuple[set, set]:
    """
    Return the structure view's free and blocked cells ahead of the robot, in map cells.

    The structure view is what the robot sees of the structure from its start (sec. 3.2:
    "the robot's or its effector's view", the recognizer's input), so its cells ahead count
    as sensed, as the far loop's do (issue 16): the plan synthesised at the end may go over
    them (the short side of an obstacle the searching episode never walked past) and the
    memory of the structure holds them. A view cell off the map reads free, so only the
    rows from the goal's to the start's (both on the map) are taken, and only the columns
    the far loop showed free at the start on each side (`span`: free left, free right; a
    map edge there is sensed blocked).
    """
    rr, rc = robot
    r0, c0 = start[0] - rr, start[1] - rc
    top = max(0, min(goal[0], start[0]) - r0)
    lo, hi = max(0, rc - span[0]), min(np.shape(view)[1], rc + span[1] + 1)
    ahead = np.asarray(view)[top:rr, lo:hi]
    out = []
    for x in (0, 1):                    # the cells as Python ints, converted in one go each
        rows, cols = np.nonzero(ahead == x)
        out.append(set(zip((rows + (r0 + top)).tolist(), (cols + (c0 + lo)).tolist())))
    return tuple(out)


def view_clearance(view, robot, side: Direction) -> int | None:
    """
    Return the cells to move sideways until the obstacle ahead ends.

    Cells the robot at `robot` (row, col) in a structure view must move toward `side` until
    the obstacle straight ahead ends, in its row of first contact, along a row below it that
    the view shows free; None with nothing ahead, a blocked way there, or an obstacle that
    runs out of the view.
    """
    # read as lists (view_rows): a few cells each, where numpy's calls cost more than the reads
    v = view if isinstance(view, list) else view_rows(view)
    r, c = int(robot[0]), int(robot[1])
    n = len(v)
    m = len(v[0]) if n else 0
    if not 0 <= c < m:
        return None
    contact = next((i for i in range(min(r, n) - 1, -1, -1) if v[i][c]), None)
    if contact is None:                            # nothing ahead in the robot's column
        return None
    step = -1 if side == Direction.LEFT else 1
    row, below = v[contact], (v[contact + 1] if contact + 1 < n else [False] * m)
    k = 1
    while 0 <= c + k * step < m:
        if below[c + k * step]:
            return None                            # a pocket: the way along the obstacle is shut
        if not row[c + k * step]:
            return k
        k += 1
    return None


def view_rows(view) -> list:
    """Return a structure view as lists of bools (view_clearance reads it so, faster)."""
    return np.asarray(view).astype(bool).tolist()


def shorter_side(view, robot) -> Direction | None:
    """
    Return the side on which the obstacle ahead ends sooner.

    The side (L or R) on which the obstacle straight ahead of the robot in a structure view
    ends sooner (view_clearance); a side without a clearance in the view counts as longer;
    None when neither side has one or both are alike.
    """
    left, right = view_clearance(view, robot, L), view_clearance(view, robot, R)
    if left == right or (left is None and right is None):
        return None
    if left is None or right is None:
        return R if left is None else L
    return L if left < right else R
