# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The recognizer's run ledger: tickets from classify to commit, and what each run has committed.

Not a paper concept: bookkeeping that keeps the experience honest when it is
served over a network (docs/architecture.md, "The ticket protocol" and "Resume").

- `issue` gives the classify answer a ticket naming the run, robot, phase and
  episode, the class the network recognised and the episode's start and goal.
- `check_commit` accepts a commit only with an open ticket of the same run,
  robot, phase and episode, the ticket's class, and (for a reached goal) a path
  no shorter than the Manhattan distance from start to goal; anything else is
  `CommitRefused` with the reason. A commit of an episode already committed is
  a `"duplicate"`: answered with the first answer, never counted again.
- `record` closes the ticket and keeps, per run and stream (robot + phase), the
  committed episodes, their answers and result rows, and the planner's random
  generator state after the last one: `resume` hands them back to a restarted
  planner (the rows of the newest KEEP_RESULTS episodes only: a planner killed
  between a commit and its row lacks at most the last one). The committed part
  (not the tickets) is saved in the knowledge file with the experience, in the
  same atomic write, so a restarted recognizer knows it too; the `MAX_RUNS`
  most recent runs are kept.
"""

from __future__ import annotations

from dataclasses import dataclass
import json
import random
import secrets
from typing import Any

#: runs whose committed episodes the knowledge file keeps (older ones are dropped)
MAX_RUNS = 8
#: largest result row a commit may carry (bytes of JSON)
MAX_RESULT_BYTES = 65536
#: result rows kept per stream (the newest): a restarted planner lacks at most the last one,
#: so older rows are blanked and the file stays small however long the run
KEEP_RESULTS = 4
#: the refusal reason that tells a planner its classify ticket is gone (recognizer restarted):
#: it runs the episode again from the random state before it
STALE_TICKET = 'stale ticket'
#: the refusal reason of a classify that asks for a commit first (Classify.commit_first) the
#: recognizer has not got yet: the planner asks again once that commit is answered
COMMIT_PENDING = 'commit pending'


class CommitRefused(ValueError):
    """A commit (or classify) the ledger refuses; the message is the reason."""


@dataclass(frozen=True)
class Ticket:
    """What one classify answer recognised, for the commit that must follow it."""

    number: int
    run_id: str
    robot: str
    phase: str
    episode: int
    class_id: int
    start: tuple[int, int]
    goal: tuple[int, int]

    @property
    def manhattan(self) -> int:
        return abs(self.start[0] - self.goal[0]) + abs(self.start[1] - self.goal[1])


def rng_to_text(rng: random.Random) -> str:
    """random.Random state as JSON text (version, 625 words, gauss_next)."""
    version, words, gauss = rng.getstate()
    return json.dumps([version, list(words), gauss], separators=(',', ':'))


def rng_from_text(rng: random.Random, text: str) -> None:
    """Restore `rng` from rng_to_text's text; ValueError names a malformed state."""
    try:
        version, words, gauss = json.loads(text)
        rng.setstate((int(version), tuple(words), gauss))    # setstate checks every word
    except (ValueError, TypeError, OverflowError) as exc:
        raise ValueError(f'malformed random generator state: {exc}') from None


def _stream(robot: str, phase: str) -> str:
    return f'{robot}|{phase}'


class RunLedger:
    """Open tickets (memory only) and each run's committed episodes (saved with the experience)."""

    def __init__(self) -> None:
        self._rng_checked = ''             # the last random state text found well formed
        self.tickets: dict[int, Ticket] = {}
        self.open_by_stream: dict[tuple[str, str], int] = {}
        # run id -> stream -> {"committed": [ep], "answers": [[stored, k, n]], "results": [row],
        #                      "rng_state": text}
        self.runs: dict[str, dict[str, dict]] = {}

    # --- tickets -------------------------------------------------------------
    def committed(self, run_id: str, robot: str, phase: str) -> dict | None:
        return self.runs.get(run_id, {}).get(_stream(robot, phase))

    def is_committed(self, run_id: str, robot: str, phase: str, episode: int) -> bool:
        s = self.committed(run_id, robot, phase)
        return s is not None and episode in s['committed']

    def issue(self, run_id: str, robot: str, phase: str, episode: int, class_id: int,
              start: tuple[int, int], goal: tuple[int, int]) -> Ticket:
        """Return a new ticket; it replaces the stream's open one (a planner runs one episode)."""
        number = secrets.randbits(63) or 1
        ticket = Ticket(number, run_id, robot, phase, int(episode), int(class_id),
                        (int(start[0]), int(start[1])), (int(goal[0]), int(goal[1])))
        old = self.open_by_stream.pop((run_id, _stream(robot, phase)), None)
        if old is not None:
            self.tickets.pop(old, None)
        self.tickets[number] = ticket
        self.open_by_stream[(run_id, _stream(robot, phase))] = number
        return ticket

    def check_commit(self, run_id: str, robot: str, phase: str, episode: int, ticket: int,
                     class_id: int, path_length: int, reached_goal: bool, rng_state: str = '',
                     result_json: str = '') -> str:
        """Return 'new' or 'duplicate', else raise CommitRefused (checked before any learning)."""
        if self.is_committed(run_id, robot, phase, episode):
            return 'duplicate'
        t = self.tickets.get(int(ticket))
        if t is None:
            raise CommitRefused(f'{STALE_TICKET}: ticket {ticket} is not open (no classify of '
                                f'this '
                                'recognizer gave it, or it was used or replaced)')
        for what, got, want in (('run', run_id, t.run_id), ('robot', robot, t.robot),
                                ('phase', phase, t.phase), ('episode', int(episode), t.episode)):
            if got != want:
                raise CommitRefused(f'ticket {ticket} was given to {what} {want!r}, not {got!r}')
        if int(class_id) != t.class_id:
            raise CommitRefused(
                f'class {class_id} is not the class {t.class_id} the ticket recognised')
        if reached_goal and int(path_length) < t.manhattan:
            raise CommitRefused(f'path length {path_length} is shorter than the Manhattan '
                                f'distance '
                                f'{t.manhattan} from start {t.start} to goal {t.goal}')
        parse_result(result_json)
        if rng_state and rng_state != self._rng_checked:
            try:
                rng_from_text(random.Random(), rng_state)
            except ValueError as exc:
                raise CommitRefused(str(exc)) from None
            # a robot's state is often the same from one commit to the next (no draw in
            # the episode): the same text is not parsed again (0.1 ms of every commit)
            self._rng_checked = rng_state
        return 'new'

    def answer(self, run_id: str, robot: str, phase: str, episode: int) -> tuple[bool, float, int]:
        """Return the (stored, k, N) first given for a committed episode."""
        s = self.committed(run_id, robot, phase)
        stored, k, n = s['answers'][s['committed'].index(episode)]
        return bool(stored), float(k), int(n)

    def record(
        self,
        run_id: str,
        robot: str,
        phase: str,
        episode: int,
        ticket: int,
        rng_state: str,
        result_json: str,
        stored: bool,
        k: float,
        n: int,
    ) -> None:
        """Close the ticket; keep the episode, its answer, result row (k, N) and the rng state."""
        self.tickets.pop(int(ticket), None)
        self.open_by_stream.pop((run_id, _stream(robot, phase)), None)
        row = parse_result(result_json)
        if row is not None:
            row.update(knowledge_level=float(k), n_classes=int(n))
        runs = self.runs.setdefault(run_id, {})
        s = runs.setdefault(_stream(robot, phase),
                            {'committed': [], 'answers': [], 'results': [], 'rng_state': ''})
        s['committed'].append(int(episode))
        s['answers'].append([bool(stored), float(k), int(n)])
        s['results'].append(json.dumps(row, sort_keys=True) if row is not None else '')
        for i in range(
            max(0, len(s['results']) - KEEP_RESULTS - 1), len(s['results']) - KEEP_RESULTS
        ):
            s['results'][i] = ''
        s['rng_state'] = str(rng_state)
        # keep the most recent runs only (dicts keep insertion order; a touched run moves last)
        self.runs[run_id] = self.runs.pop(run_id)
        while len(self.runs) > MAX_RUNS:
            self.runs.pop(next(iter(self.runs)))

    def resume(self, run_id: str, robot: str, phase: str) -> tuple[list[int], str, list[str]]:
        """Return (committed episodes ascending, rng state after the last, their result rows)."""
        s = self.committed(run_id, robot, phase)
        if s is None:
            return [], '', []
        order = sorted(range(len(s['committed'])), key=lambda i: s['committed'][i])
        return [s['committed'][i] for i in order], s['rng_state'], [s['results'][i] for i in order]

    # --- state ---------------------------------------------------------------
    def to_state(self) -> dict:
        """Return a copy of the committed runs (what the knowledge file keeps)."""
        return {run_id: {key: {'committed': list(s['committed']),
                               'answers': [list(a) for a in s['answers']],
                               'results': list(s['results']), 'rng_state': s['rng_state']}
                         for key, s in streams.items()}
                for run_id, streams in self.runs.items()}

    @classmethod
    def from_state(cls, state: Any) -> 'RunLedger':
        """Validate and load; ValueError names what is wrong."""
        out = cls()
        if not isinstance(state, dict):
            raise ValueError('runs must be a mapping of run ids')
        for run_id, streams in state.items():
            if not isinstance(streams, dict):
                raise ValueError(f'runs.{run_id} must be a mapping of streams')
            for key, s in streams.items():
                where = f'runs.{run_id}.{key}'
                if not isinstance(s, dict) or set(s) != {
                    'committed',
                    'answers',
                    'results',
                    'rng_state',
                }:
                    raise ValueError(
                        f'{where} needs exactly committed, answers, results, rng_state')
                c, a, r = s['committed'], s['answers'], s['results']
                if not (isinstance(c, list) and isinstance(a, list) and isinstance(r, list)
                        and len(c) == len(a) == len(r)):
                    raise ValueError(
                        f'{where}: committed, answers and results must be lists of one length')
                if not all(type(e) is int and e >= 0 for e in c) or len(set(c)) != len(c):
                    raise ValueError(f'{where}.committed must hold distinct episode numbers >= 0')
                if not all(isinstance(x, list) and len(x) == 3 and isinstance(x[0], bool)
                           and isinstance(x[1], (int, float)) and type(x[2]) is int for x in a):
                    raise ValueError(f'{where}.answers must hold [stored, k, N] triples')
                if not all(isinstance(x, str) for x in r) or not isinstance(s['rng_state'], str):
                    raise ValueError(f'{where}: results and rng_state must be strings')
                if s['rng_state']:
                    rng_from_text(random.Random(), s['rng_state'])
        out.runs = json.loads(json.dumps(state))
        return out


def parse_result(text: str) -> dict | None:
    """Return a commit's result row: None when empty; CommitRefused unless a small JSON object."""
    if not text:
        return None
    if len(text) > MAX_RESULT_BYTES:
        raise CommitRefused(f'result row of {len(text)} bytes is larger than {MAX_RESULT_BYTES}')
    try:
        row = json.loads(text)
    except ValueError as exc:
        raise CommitRefused(f'result row is not JSON: {exc}') from None
    if not isinstance(row, dict):
        raise CommitRefused('result row must be a JSON object')
    return row
