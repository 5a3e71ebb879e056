# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Fleet mode: two robot graphs sharing one recognizer (real processes over Fast DDS)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from ros_helpers import SMOKE

SEED = 3


def _pairs_file(path: Path) -> Path:
    """wall, wall, cup, cup: dealt to two robots, each robot meets each structure once."""
    from artplan_ros.core.scenarios import dump_scenarios, load_scenarios

    by_name = {s.name: s for s in load_scenarios(SMOKE)}
    items = [dataclasses.replace(by_name[n], name=f'{n}_{k}')
             for n in ('smoke_wall', 'smoke_cup') for k in (1, 2)]
    path.write_text(dump_scenarios(items), encoding='utf-8')
    return path


def test_deal_and_turn_order():
    from artplan_ros.fleet import deal, turn_order

    assert [list(share) for share in deal(list('abcde'), 2)] == [list('ace'), list('bd')]
    assert turn_order([3, 2]) == [(0, 0), (1, 0), (0, 1), (1, 1), (0, 2)]
    with pytest.raises(ValueError):
        deal(list('ab'), 3)


def test_without_sharing_the_second_robot_would_search(tmp_path):
    """Control for the fleet test: with one experience per robot, robot2 searches too."""
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.fleet import run_fleet_inprocess

    eps = run_fleet_inprocess(load_scenarios(_pairs_file(
        tmp_path / 'pairs.yaml')), 2, SEED, shared=False)
    assert [e.robot for e in eps] == ['/robot1', '/robot2'] * 2
    assert all(e.result.searched and not e.result.used_plan for e in eps)


@pytest.mark.ros
@pytest.mark.slow
def test_second_robot_solves_from_shared_experience(tmp_path, ros_env):
    """robot2 meets the wall and the cup after robot1 solved them: plan, no search, first time."""
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.fleet import run_fleet, run_fleet_inprocess

    pairs = _pairs_file(tmp_path / 'pairs.yaml')
    run = run_fleet(pairs, 2, seed=SEED, out_dir=tmp_path / 'fleet', env=ros_env, timeout=400)
    eps = run.episodes
    assert [(e.robot, e.result.scenario) for e in eps] == [
        ('/robot1', 'smoke_wall_1'), ('/robot2', 'smoke_wall_2'),
        ('/robot1', 'smoke_cup_1'), ('/robot2', 'smoke_cup_2')]
    for first, second in ((eps[0], eps[1]), (eps[2], eps[3])):
        a, b = first.result, second.result
        assert a.new_class and a.searched and a.reached_goal, a
        assert b.class_id == a.class_id and not b.new_class, b     # recognised: robot1's class
        assert b.used_plan and not b.searched and b.reached_goal, b

    # deterministic: the in-process fleet (same core calls, same order) gives the same episodes
    expected = run_fleet_inprocess(load_scenarios(pairs), 2, SEED)
    assert [e.to_dict() for e in eps] == [e.to_dict() for e in expected]

    # the recognizer saw the turns in order: robot1's classify+commit, then robot2's, ...
    seen = []
    for item in run.order:
        if not seen or seen[-1] != item:          # a planner retry repeats a request
            seen.append(item)
    assert seen == [(op, r, e) for e in (0, 1) for r in ('/robot1', '/robot2')
                    for op in ('classify', 'commit')]
    assert run.requests['classify'] >= 4 and run.requests['commit'] >= 4
