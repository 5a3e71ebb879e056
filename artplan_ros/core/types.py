# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Small value types shared by the core modules, the nodes and the CLI.

Coordinates are (row, col) with row 0 at the top of the map, the goal side.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, MISSING
from enum import IntEnum


def quick_init(cls):
    """
    Give a frozen dataclass an __init__ that fills the instance's __dict__ directly.

    A frozen dataclass's own __init__ sets each field through object.__setattr__, about
    0.15 us a field: the lock-step loop makes a 15-field SensorReading, a MoveOutcome and
    one or two Moves every step, which cost more than the sensing and the move themselves.
    This __init__ takes the same arguments with the same defaults, stores them in field
    order and calls __post_init__ as the generated one does; the instances, their
    equality, hash, repr, immutability and pickling are the dataclass's own. Apply it
    above @dataclass(frozen=True) (plain defaults only: no default_factory).
    """
    names, defaults, params = [], {}, []
    for f in fields(cls):
        if not f.init or f.default_factory is not MISSING or f.kw_only:
            raise TypeError(f'quick_init: field {f.name!r} of {cls.__name__} is not plain')
        names.append(f.name)
        if f.default is MISSING:
            params.append(f.name)
        else:
            defaults[f'_default_{f.name}'] = f.default
            params.append(f'{f.name}=_default_{f.name}')
    body = ['    _d = self.__dict__'] + [f'    _d[{n!r}] = {n}' for n in names]
    if hasattr(cls, '__post_init__'):
        body.append('    self.__post_init__()')
    src = f'def __init__(self, {", ".join(params)}):\n' + '\n'.join(body) + '\n'
    namespace = dict(defaults)
    exec(src, namespace)                    # as dataclasses builds its own __init__
    init = namespace['__init__']
    init.__qualname__ = f'{cls.__qualname__}.__init__'
    init.__doc__ = cls.__init__.__doc__
    cls.__init__ = init
    return cls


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

    def __init__(self, direction: Direction, distance: int = 1) -> None:
        # the planner makes a Move every step: converted only when not of the type already
        # (Direction(...) of a Direction costs more than the rest of the Move), and stored in
        # __dict__ at once, as quick_init does, not through the frozen class's __setattr__
        if type(direction) is not Direction:
            direction = Direction(direction)
        value = distance if type(distance) is int else int(distance)
        if value < 1:
            raise ValueError(f'move distance must be at least 1, got {distance}')
        fields_ = self.__dict__
        fields_['direction'] = direction
        fields_['distance'] = value

    def __str__(self) -> str:
        return f'{self.direction.letter}m({self.distance})'


@quick_init
@dataclass(frozen=True)
class MoveOutcome:
    """What the work space did with a move: it stops at contact (a collision)."""

    move: Move
    moved: int
    collision: bool
    position: tuple[int, int]
    reached_goal: bool


@quick_init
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
