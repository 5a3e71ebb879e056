# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Real experiences for the persistence, fuzz and reliability tests (real ART and planner)."""

from __future__ import annotations

import functools

from artplan_ros.core.engine import run_episode
from artplan_ros.core.experience import Experience
from artplan_ros.core.generator import generate_training_set
from artplan_ros.core.planner import Planner
from artplan_ros.core.vision import VisionSensor


@functools.lru_cache(maxsize=None)
def _scenarios():
    return tuple(generate_training_set())


def trained_experience(episodes: int = 6, seed: int = 1, experience: Experience | None = None,
                       offset: int = 0) -> Experience:
    """Return an Experience after `episodes` in-process episodes of the training set."""
    exp = experience if experience is not None else Experience()
    scenarios = _scenarios()
    planner, vision = Planner(seed=seed), VisionSensor()
    for i in range(episodes):
        run_episode(scenarios[(offset + i) % len(scenarios)], planner, exp, vision, index=i)
    return exp


def experience_states(count: int, seed: int = 1) -> list[dict]:
    """States after 1..count episodes of one robot: each differs from the previous one."""
    exp, out = Experience(), []
    scenarios = _scenarios()
    planner, vision = Planner(seed=seed), VisionSensor()
    for i in range(count):
        run_episode(scenarios[i % len(scenarios)], planner, exp, vision, index=i)
        out.append(exp.to_state())
    return out
