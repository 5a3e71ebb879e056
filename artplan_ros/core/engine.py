# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The in-process engine: the lock-step episode of docs/architecture.md, no ROS."""

from __future__ import annotations

from typing import Callable, Iterable, Sequence

from .experience import Experience
from .planner import Planner
from .scenarios import Scenario
from .shortest import shortest_path_length
from .types import EpisodeResult
from .vision import VisionSensor
from .workspace import WorkSpace


def run_episode(scenario: Scenario, planner: Planner, experience: Experience,
                vision: VisionSensor, index: int = 0, phase: str = 'run',
                shortest: int | None = None) -> EpisodeResult:
    """
    Classify, begin, sense/decide/apply/observe until done, finish, commit.

    `shortest`: the scenario's shortest path length when known already (the yardstick the
    result reports; computed here without it).
    """
    grid = scenario.grid
    world = WorkSpace(scenario)
    view = vision.structure_view(grid, scenario.start)
    recognition, plan = experience.recall(view)
    planner.begin_episode(scenario.start, scenario.goal, recognition, plan, view=view,
                          view_robot=vision.robot_cell)
    rows = world.cells                  # the sensor reads the work space's rows (GridRows)
    reading = vision.sense(rows, scenario.start)
    while (move := planner.decide(reading)) is not None:
        outcome = world.apply(move)
        planner.observe(outcome)
        reading = vision.sense(rows, outcome.position)
    summary, new_plan = planner.finish()
    _, k, n = experience.commit(recognition.class_id, new_plan, summary.path_length,
                                summary.reached_goal, summary.plan_failed_at is not None)
    if shortest is None:
        shortest = shortest_path_length(grid, scenario.start, scenario.goal)
    return summary.to_result(index, phase, scenario.name, scenario.paradigm, recognition, k, n,
                             shortest)


def run_scenarios(scenarios: Iterable[Scenario], planner: Planner, experience: Experience,
                  vision: VisionSensor, phase: str = 'run', start_index: int = 0,
                  progress: Callable[[EpisodeResult], None] | None = None,
                  shortest: Sequence[int | None] | None = None) -> list[EpisodeResult]:
    """Run the scenarios in order with one planner and one experience (`shortest`: lengths)."""
    results = []
    for i, s in enumerate(scenarios):
        res = run_episode(s, planner, experience, vision, index=start_index + i, phase=phase,
                          shortest=shortest[i] if shortest is not None else None)
        results.append(res)
        if progress is not None:
            progress(res)
    return results
