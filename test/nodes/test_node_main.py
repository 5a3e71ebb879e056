# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Every node program's main(): the demos' init / spin / try_shutdown with the exit-code contract.

0 after SIGINT or SIGTERM (covered with the whole graph in test_graph.py); 2 and one
`[<node>] error: ...` line when it cannot start, here when rcl refuses the --ros-args.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

NODES = ['world', 'vision', 'planner', 'recognizer', 'recorder']


@pytest.mark.parametrize('name', NODES)
@pytest.mark.parametrize(
    'bad', [['--params-file', '/nonexistent/params.yaml'], ['-r', 'no_separator']]
)
def test_a_node_that_cannot_start_ros_exits_2_with_one_line(ros_env, name, bad):
    r = subprocess.run(
        [sys.executable, '-m', f'artplan_ros.nodes.{name}', '--ros-args', *bad],
        env=ros_env,
        capture_output=True,
        text=True,
        timeout=120,
        stdin=subprocess.DEVNULL,
    )
    ours = [ln for ln in r.stderr.splitlines() if ln.startswith(f'[{name}] ')]
    assert r.returncode == 2, r.stderr
    assert len(ours) == 1 and ours[0].startswith(f'[{name}] error: cannot start ROS:'), r.stderr
    assert bad[1] in ours[0] and 'Traceback' not in r.stderr, r.stderr
