# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Real experiences for the persistence, fuzz and reliability tests (real ART and planner)."""

from __future__ import annotations

import functools
import os
import signal
import time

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


def kill_child_at_random(child, rng, longest: float) -> list[int]:
    """
    Fork `child(wfd)`, SIGKILL it 0..`longest` s later; the indices it wrote to the pipe.

    `child` writes each index it finished (acknowledged, saved) to the pipe `wfd` and
    ends with os._exit; the kill must be what ended it.
    """
    rfd, wfd = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(rfd)
        child(wfd)
    os.close(wfd)
    time.sleep(rng.uniform(0.0, longest))
    os.kill(pid, signal.SIGKILL)
    _, status = os.waitpid(pid, 0)
    assert os.WIFSIGNALED(status) and os.WTERMSIG(status) == signal.SIGKILL
    with os.fdopen(rfd) as fh:
        return [int(x) for x in fh.read().split()]
