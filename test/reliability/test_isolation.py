# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Runs are isolated by default: two `artplan run`s on one machine and domain cannot hear each other.

Real CLI processes (graph engine: real nodes over Fast DDS). Each run lives under
/artplan/<run id>; a message of another run that reaches a node anyway (a flood on
its topic) is dropped with one throttled log line.
"""

from __future__ import annotations

import json
import time

from artplan_ros.core.scenarios import dump_scenarios, load_scenarios
import pytest
from rel_helpers import NodeProc, piped, Probe, REPO
import yaml

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SMOKE = REPO / 'config' / 'scenarios' / 'smoke.yaml'


def _episodes(out):
    return json.loads((out / 'results.json').read_text())['episodes']


def _cli(args, env=None):
    return piped('artplan_ros', *args, env=env)


def _strip(episodes):
    return [{k: v for k, v in e.items() if k != 'wall_time_s'} for e in episodes]


def test_two_runs_started_at_once_both_match_the_inprocess_episodes(tmp_path, ros_env):
    other = tmp_path / 'reversed.yaml'
    other.write_text(dump_scenarios(list(reversed(load_scenarios(SMOKE)))), encoding='utf-8')
    runs = {'a': (SMOKE, 5), 'b': (other, 6)}
    procs = {
        name: _cli(
            [
                'run',
                '--scenarios',
                str(f),
                '--engine',
                'graph',
                '--seed',
                str(seed),
                '--out',
                str(tmp_path / name),
            ],
            env=ros_env,
        )
        for name, (f, seed) in runs.items()
    }
    outputs = {name: p.communicate(timeout=300) for name, p in procs.items()}
    for name, (f, seed) in runs.items():
        assert procs[name].returncode == 0, outputs[name][1][-3000:]
        ref = _cli(['run', '--scenarios', str(f), '--engine', 'inprocess', '--seed', str(seed),
                    '--out', str(tmp_path / f'{name}-ref')])
        _, err = ref.communicate(timeout=300)
        assert ref.returncode == 0, err
        assert _strip(_episodes(tmp_path / name)
                      ) == _strip(_episodes(tmp_path / f'{name}-ref')), name
    ids = {name: yaml.safe_load((tmp_path / name / 'graph-params.yaml').read_text())['/**/planner']
           ['ros__parameters']['run_id'] for name in runs}
    assert ids['a'] != ids['b'] and all(i.startswith('run_') for i in ids.values())
    for name in runs:  # each run's nodes were in a namespace of its own, and the CLI said which
        line = f'in namespace /artplan/{ids[name]} '
        assert line in (tmp_path / name / 'logs' / 'bringup.log').read_text()
        assert (
            f'graph run {ids[name]}: nodes in namespace /artplan/{ids[name]} ' in outputs[name][1]
        )


def test_a_flood_of_stray_sensor_flags_is_dropped_with_throttled_lines(tmp_path, ros_env):
    """10,000 sensor_flags of another run or an unawaited episode: a few lines, not thousands."""
    from artplan_msgs.msg import SensorFlags
    from artplan_ros.nodes.common import QOS_STEP

    planner = NodeProc('planner', tmp_path, {
                       'run_id': 'run_mine', 'startup_timeout': 600.0}, env=ros_env)
    probe = Probe('flooder')
    try:
        pub = probe.node.create_publisher(SensorFlags, 'sensor_flags', QOS_STEP)
        probe.wait_matched(pub, timeout=120)
        planner.wait_log('waiting for:', timeout=120)
        for i in range(5000):
            pub.publish(SensorFlags(run_id='run_other', episode=3, step=i))
            pub.publish(SensorFlags(run_id='run_mine', episode=99, step=i))
            if i % 500 == 0:
                probe.spin_until(lambda: False, 0.01)
        time.sleep(2.0)
        planner.wait_log('dropped sensor_flags (episode 99', timeout=30)
        text = planner.text()
        other = text.count("dropped sensor_flags of run 'run_other'")
        stray = text.count('dropped sensor_flags (episode 99')
        assert 1 <= other <= 4 and 1 <= stray <= 4, (other, stray, text[-3000:])
        assert planner.proc.poll() is None
    finally:
        probe.close()
        planner.stop()
