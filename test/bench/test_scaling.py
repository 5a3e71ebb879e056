# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""bench.scaling judges the big-map target on the worst of its worlds (no timing here)."""

from __future__ import annotations

from bench.scaling import over_worlds, world_seeds, WORLDS_PER_SIZE


def test_the_worlds_are_the_old_one_and_the_next_seeds():
    assert list(world_seeds(256)) == list(range(256, 256 + WORLDS_PER_SIZE))
    assert WORLDS_PER_SIZE >= 5


def test_the_judged_reading_is_the_worst_world_not_the_median():
    # (ours s, Bug2 s, len/short, moves, reached) per world; ratios 8, 3, 30, 9, 6
    times = {256: (8, 1), 257: (3, 1), 258: (60, 2), 259: (9, 1), 260: (6, 1)}
    worlds = {(256, s): (a, b, 1.2, 100, True) for s, (a, b) in times.items()}
    paired = {(256, s): float(i + 1) for i, s in enumerate(times)}
    ratios, median, worst, cpu_median, cpu_worst = over_worlds(worlds, paired, 256)
    assert ratios == {256: 8.0, 257: 3.0, 258: 30.0, 259: 9.0, 260: 6.0}
    assert worst == 258 and ratios[worst] == 30.0
    assert median == 8.0
    assert cpu_median == 3.0 and cpu_worst == 5.0
