# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""launch/artplan.launch.yaml: one launch file for ros2 launch, bringup, run_graph and fleet."""

from __future__ import annotations

import json
from pathlib import Path
import sys

import pytest
from ros_helpers import PARAMS_FILE, REPO, SMOKE
import yaml

LAUNCH = REPO / 'launch' / 'artplan.launch.yaml'


def _bringup(*args: str) -> list[str]:
    return [sys.executable, '-m', 'artplan_ros.nodes.bringup', *args]


def test_the_launch_file_describes_the_graph_in_the_supported_subset():
    from artplan_ros.launch_file import read_launch

    nodes = read_launch(LAUNCH, {'namespace': '/robot7', 'scenario_file': str(SMOKE),
                                 'classify': '/fleet/sequencer/classify'})
    assert [n.name for n in nodes] == ['recorder', 'recognizer', 'world', 'vision', 'planner']
    assert {(n.pkg, n.exec, n.namespace) for n in nodes} == {
        ('artplan_ros', name, '/robot7')
        for name in ('recorder', 'recognizer', 'world', 'vision', 'planner')
    }
    by = {n.name: n for n in nodes}
    assert by['world'].values() == {'scenario_file': str(SMOKE)}
    assert by['planner'].remaps == [
        ('classify', '/fleet/sequencer/classify'),
        ('commit_episode', 'commit_episode'),
        ('resume', 'resume'),
    ]
    for n in nodes:                  # $(find-pkg-share artplan_ros)/config/artplan.yaml, resolved
        files = [p for p in n.params if isinstance(p, Path)]
        assert len(files) == 1 and files[0].name == 'artplan.yaml' and files[0].is_file(), n
        assert yaml.safe_load(files[0].read_text()) == yaml.safe_load(PARAMS_FILE.read_text())


def test_the_launch_file_is_installed_where_ros2_launch_looks():
    from artplan_ros.share import package_share

    share = package_share()
    assert share is not None and (share / 'launch' / 'artplan.launch.yaml').is_file()
    assert (share / 'launch' / 'artplan.launch.yaml').read_text() == LAUNCH.read_text()


@pytest.mark.parametrize('text, named', [
    ('launch:\n- include: {file: other.launch.yaml}\n', "unsupported key 'include'"),
    ('launch:\n- node: {pkg: artplan_ros, exec: world, name: world, output: screen}\n',
     "unsupported key 'output'"),
    ('launch:\n- arg: {name: a, default: x, description: d}\n', "unsupported key 'description'"),
    ('launch:\n- node: {pkg: artplan_ros, exec: world, name: world, param: [{from: f, x: 1}]}\n',
     "unsupported key 'x'"),
    ('launch:\n- node: {pkg: artplan_ros, exec: world, name: $(env USER)}\n',
     'unsupported substitution $(env USER)'),
    ('launch:\n- node: {pkg: artplan_ros, exec: world, name: $(var nope)}\n',
     '$(var nope) names no launch argument'),
    ('launch:\n  node: {}\n', "'launch' must be a list"),
    ('other: 1\n', "unsupported key 'other'"),
])
def test_the_interpreter_refuses_what_it_does_not_support(tmp_path, text, named):
    from artplan_ros.launch_file import LaunchFileError, read_launch

    f = tmp_path / 'x.launch.yaml'
    f.write_text(text)
    with pytest.raises(LaunchFileError) as err:
        read_launch(f)
    assert named in str(err.value) and str(f) in str(err.value), str(err.value)


def test_an_undeclared_launch_argument_is_refused():
    from artplan_ros.launch_file import LaunchFileError, read_launch

    with pytest.raises(LaunchFileError, match=r"unknown launch argument\(s\) \['scenario'\]"):
        read_launch(LAUNCH, {'scenario': 'x.yaml'})


def test_remap_rules_aimed_at_one_node_of_a_shared_process_reach_that_node_only():
    """
    ros_args(target=...): bringup --live composes the live node into the world's process.

    A plain `-r __node:=world` would rename every node of that process (the live node
    too); aimed at the node's own name, each node of the process gets its own name,
    namespace and remaps.
    """
    import rclpy
    from rclpy.node import Node

    from artplan_ros.launch_file import NodeSpec

    world = NodeSpec('artplan_ros', 'world', 'world2', '/robot', remaps=[('map', 'ext_map')])
    live = NodeSpec('artplan_ros', 'live', 'live', '/robot')
    args = world.ros_args(target='world') + live.ros_args(target='live')
    assert args[:2] == ['-r', 'world:__node:=world2'] and 'world2:map:=ext_map' in args
    ctx = rclpy.Context()
    rclpy.init(args=['x', '--ros-args', *args], context=ctx)
    try:
        a, b = Node('world', context=ctx), Node('live', context=ctx)
        assert (a.get_fully_qualified_name(), b.get_fully_qualified_name()) == (
            '/robot/world2', '/robot/live')
        assert a.resolve_topic_name('map') == '/robot/ext_map'
        assert b.resolve_topic_name('map') == '/robot/map'
        a.destroy_node()
        b.destroy_node()
    finally:
        ctx.try_shutdown()


def test_bringup_refuses_a_launch_file_with_an_unsupported_key_in_one_line(procs, tmp_path):
    bad = tmp_path / 'bad.launch.yaml'
    bad.write_text(LAUNCH.read_text().replace(
        '    exec: world\n', '    exec: world\n    respawn: true\n'))
    b = procs.start('bringup', _bringup('--launch-file', str(bad),
                    '--log-dir', str(tmp_path / 'logs')))
    assert b.wait(60) != 0
    lines = [ln for ln in b.output().splitlines() if ln.strip()]
    assert len(lines) == 1 and "unsupported key 'respawn'" in lines[0] and str(
        bad) in lines[0], lines
    assert not (tmp_path / 'logs' / 'world.log').exists()          # no node was started


@pytest.mark.ros
@pytest.mark.slow
def test_bringup_from_the_launch_file_runs_the_smoke_scenarios_and_exits_0(procs, tmp_path):
    results = tmp_path / 'results.jsonl'
    b = procs.start('bringup', _bringup('--launch-file', str(LAUNCH), f'scenario_file:={SMOKE}',
                                        '--log-dir', str(tmp_path / 'logs'),
                                        '-p', f'results_file:={results}',
                                        '-p', 'seed:=5'))
    assert b.wait(240) == 0, b.output()
    lines = results.read_text().splitlines()
    assert [json.loads(ln)['index'] for ln in lines] == [0, 1, 2, 3], lines
    assert 'planner finished its scenarios' in b.output()
    assert 'killing it' not in b.output()
    for name in ('world', 'vision', 'planner', 'recognizer'):
        log = (tmp_path / 'logs' / f'{name}.log').read_text()
        assert 'Traceback' not in log, log
