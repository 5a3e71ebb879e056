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


_CHILD = """
import gc, sys
import rclpy
from artplan_ros.nodes import recognizer

alive = []


def at_shutdown():
    alive.append(any(isinstance(o, recognizer.RecognizerNode) for o in gc.get_objects()))


rclpy.get_default_context().on_shutdown(at_shutdown)
code = recognizer.main(['--ros-args', '-p', 'knowledge_file:=' + sys.argv[1]])
print('exit', code, 'alive at shutdown', alive)
"""


def test_a_node_refusing_its_start_is_gone_before_rclpy_shuts_down(ros_env, tmp_path):
    """
    Check that a node whose constructor refused its start leaves inside startup_failed.

    The refusal's error (raised `from None`, so its context's traceback still holds the
    constructor's frame and the node) must let go of the node before rclpy shuts down,
    which startup_failed does inside the domain's leave lock; left to the end of the
    program, the node's DDS participant went unlocked (a hang in Fast DDS 2.14).
    """
    bad = tmp_path / 'bad.knowledge.json'
    bad.write_text('{"not": "a knowledge file', encoding='utf-8')
    r = subprocess.run([sys.executable, '-c', _CHILD, str(bad)], env=ros_env,
                       capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)
    assert '[recognizer] error: cannot start the recognizer:' in r.stderr, r.stderr
    assert r.stdout.strip().endswith('exit 2 alive at shutdown [False]'), (r.stdout, r.stderr)
