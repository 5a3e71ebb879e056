# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Knowledge level k (eqs. 15-16), both readings."""

from artplan_ros.core.knowledge import KnowledgeLevel
import pytest


def test_careful_reading_k_near_n_when_stable_and_jumps_with_new_class():
    k = KnowledgeLevel()
    k.record(0, 20)
    assert k.value() == pytest.approx(1.0)
    k.record(0, 20)
    k.record(1, 30)
    assert k.value() == pytest.approx(2.0)
    k.record(0, 10)          # a shorter path than the class average: k_0 rises
    assert k.class_level(0) == pytest.approx((50 / 3) / 10)


def test_printed_reading_is_the_inverse():
    a, b = KnowledgeLevel(), KnowledgeLevel(reading='printed')
    for kl in (a, b):
        kl.record(0, 20)
        kl.record(0, 10)
    assert a.class_level(0) * b.class_level(0) == pytest.approx(1.0)


def test_unsolved_and_unknown_classes_do_not_count_and_state_round_trips():
    k = KnowledgeLevel()
    k.record(-1, 10)
    k.record(3, 0)
    assert k.value() == 0.0
    k.record(2, 12)
    assert KnowledgeLevel.from_state(k.to_state()).value() == k.value()
    with pytest.raises(ValueError):
        KnowledgeLevel(reading='other')
