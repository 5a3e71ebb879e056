# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Small value types shared by the core modules, the nodes and the CLI.

Coordinates are (row, col) with row 0 at the top of the map, the goal side.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum


class Direction(IntEnum):
    """The four actions of A(s) (paper, section 3.1); values match artplan_msgs/Move."""

    FORWARD = 0
    BACKWARD = 1
    LEFT = 2
    RIGHT = 3

    @property
    def delta(self) -> tuple[int, int]:
        """(d_row, d_col) of one cell in this direction: forward is row - 1."""
        return _DELTAS[self]

    @property
    def opposite(self) -> 'Direction':
        return _OPPOSITE[self]

    @property
    def letter(self) -> str:
        """f, b, l or r: the fm/bm/lm/rm of an action plan."""
        return 'fblr'[self]


_DELTAS = {
    Direction.FORWARD: (-1, 0),
    Direction.BACKWARD: (1, 0),
    Direction.LEFT: (0, -1),
    Direction.RIGHT: (0, 1),
}
_OPPOSITE = {
    Direction.FORWARD: Direction.BACKWARD,
    Direction.BACKWARD: Direction.FORWARD,
    Direction.LEFT: Direction.RIGHT,
    Direction.RIGHT: Direction.LEFT,
}


@dataclass(frozen=True)
class Move:
    """One action: `distance` cells in `direction` (lm(d), rm(d), fm(d), bm(d))."""

    direction: Direction
    distance: int = 1

    def __post_init__(self) -> None:
        # converted only when not of the type already: the planner makes a Move every step,
        # and Direction(...) of a Direction costs more than the rest of the Move
        if type(self.direction) is not Direction:
            object.__setattr__(self, 'direction', Direction(self.direction))
        distance = self.distance if type(self.distance) is int else int(self.distance)
        if distance < 1:
            raise ValueError(f'move distance must be at least 1, got {self.distance}')
        if distance is not self.distance:
            object.__setattr__(self, 'distance', distance)

    def __str__(self) -> str:
        return f'{self.direction.letter}m({self.distance})'


@dataclass(frozen=True)
class MoveOutcome:
    """What the work space did with a move: it stops at contact (a collision)."""

    move: Move
    moved: int
    collision: bool
    position: tuple[int, int]
    reached_goal: bool


@dataclass(frozen=True)
class SensorReading:
    """
    The vision sensor's report at one position (paper, section 3.1).

    Near-loop flags (front/left/right/back) drive the search strategy; far-loop
    flags look further ahead; free_* count free cells before the first
    obstacle or the map edge, capped at the far range.
    """

    position: tuple[int, int]
    front: bool
    left: bool
    right: bool
    back: bool
    far_front: bool
    far_left: bool
    far_right: bool
    far_back: bool
    free_front: int
    free_left: int
    free_right: int
    free_back: int
    near_range: int
    far_range: int

    def free(self, direction: Direction) -> int:
        return (self.free_front, self.free_back, self.free_left, self.free_right)[direction]

    def blocked(self, direction: Direction) -> bool:
        """Near-loop flag for a direction."""
        return (self.front, self.back, self.left, self.right)[direction]


@dataclass(frozen=True)
class Recognition:
    """The ART network's answer for one structure (paper, section 3.2.2)."""

    class_id: int
    choice: float
    new_class: bool
    n_classes: int
    learned: bool = True


@dataclass
class EpisodeResult:
    """One episode, as written to results.json and published as EpisodeResult."""

    index: int
    phase: str
    scenario: str
    paradigm: str
    class_id: int
    new_class: bool
    used_plan: bool
    searched: bool
    reached_goal: bool
    stop_reason: str
    path_length: int
    moves: int
    collisions: int
    total_reward: float
    knowledge_level: float
    n_classes: int
    shortest_path: int = 0
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        d = {k: getattr(self, k) for k in (
            'index', 'phase', 'scenario', 'paradigm', 'class_id', 'new_class', 'used_plan',
            'searched', 'reached_goal', 'stop_reason', 'path_length', 'moves', 'collisions',
            'total_reward', 'knowledge_level', 'n_classes', 'shortest_path')}
        d.update(self.extra)
        return d
