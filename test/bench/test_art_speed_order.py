# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""bench.art_speed times every contender alike: same runs, carry-over balanced order."""

from __future__ import annotations

from collections import Counter

from bench.art_speed import balanced_order, timed_balanced
import pytest


def _followers(order):
    """Return how often b runs right after a, the order taken as a loop (it is repeated)."""
    return Counter(zip(order, order[1:] + order[:1]))


def _balanced(order, n):
    pairs = _followers(order)
    want = {(a, b) for a in range(n) for b in range(n) if a != b}
    return set(pairs) == want and len(set(pairs.values())) == 1


@pytest.mark.parametrize('n, repeats', [(2, 8), (3, 2), (4, 8), (4, 9), (5, 3)])
def test_every_contender_follows_every_other_equally_often(n, repeats):
    order = balanced_order(n, repeats)
    runs = Counter(order)
    assert sorted(runs) == list(range(n))
    assert len(set(runs.values())) == 1 and runs[0] >= repeats
    assert _balanced(order, n)


def test_a_plain_rotation_is_not_balanced():
    # what the bench did before: one order, rotated by one each round
    n, rounds = 4, 8
    items = list(range(n))
    rotation = [k for r in range(rounds) for k in items[r % n:] + items[:r % n]]
    assert not _balanced(rotation, n)


def test_timed_balanced_runs_each_contender_the_same_number_of_times():
    calls = Counter()

    def contender(name):
        def run():
            calls[name] += 1
            return name
        return run

    out = timed_balanced([(k, contender(k)) for k in 'abcd'], 8)
    assert set(calls.values()) == {9}
    assert {k: len(v[2]) for k, v in out.items()} == dict.fromkeys('abcd', 9)
    assert all(v[1] == k and v[0] == min(v[2]) for k, v in out.items())
