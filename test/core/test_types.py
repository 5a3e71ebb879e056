# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The per-step value types' own __init__ (fields set in the instance dict) keeps the contract."""

import dataclasses
import inspect

from artplan_ros.core.types import Direction, Move, MoveOutcome, SensorReading
import pytest

TYPES = (Move, MoveOutcome, SensorReading)


@pytest.mark.parametrize('cls', TYPES, ids=lambda c: c.__name__)
def test_init_takes_exactly_the_fields_in_order(cls):
    params = [p for p in inspect.signature(cls.__init__).parameters if p != 'self']
    assert params == [f.name for f in dataclasses.fields(cls)]


def _values(cls):
    """Return a distinct value per field: a field the __init__ forgets or swaps shows."""
    return {f.name: ('value of', f.name) for f in dataclasses.fields(cls)}


@pytest.mark.parametrize('cls', (MoveOutcome, SensorReading), ids=lambda c: c.__name__)
def test_every_field_is_set_to_its_argument(cls):
    values = _values(cls)
    obj = cls(*values.values())
    assert {k: getattr(obj, k) for k in values} == values
    assert cls(**values) == obj and hash(cls(**values)) == hash(obj)
    assert dataclasses.asdict(obj) == values
    assert dataclasses.replace(obj) == obj


@pytest.mark.parametrize('cls', (MoveOutcome, SensorReading), ids=lambda c: c.__name__)
def test_still_frozen(cls):
    obj = cls(*_values(cls).values())
    name = dataclasses.fields(cls)[1].name
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(obj, name, 99)


def test_move_converts_and_checks_as_before():
    m = Move(2, 3.0)
    assert m.direction is Direction.LEFT and m.distance == 3 and type(m.distance) is int
    assert Move(Direction.RIGHT) == Move(direction=Direction.RIGHT, distance=1)
    assert str(Move(Direction.FORWARD, 4)) == 'fm(4)'
    with pytest.raises(ValueError, match='at least 1, got 0'):
        Move(Direction.FORWARD, 0)
    with pytest.raises(ValueError):
        Move(7, 1)                      # no such direction
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.distance = 5
    assert dataclasses.replace(m, distance=2) == Move(Direction.LEFT, 2)
