# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The world node's shortest path lengths: searched once, kept, then read (no scipy at start).

A world node on a scenario file it has not seen searches the lengths (and warms scipy
up); the lengths it found are kept (core.shortest.keep_lengths), so the next world node
on the same file has every length at start, needs no search and never imports scipy.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import subprocess
import sys
import time

from artplan_ros.core.scenarios import load_scenarios
from artplan_ros.core.shortest import shortest_path_length

REPO = Path(__file__).resolve().parents[2]
SMOKE = REPO / 'config' / 'scenarios' / 'smoke.yaml'

_WORLD = """
import json, sys, threading
import rclpy
from artplan_ros.core import shortest
shortest._TABLE = sys.argv[2]                   # the test's own table
from artplan_ros.nodes.world import WorldNode
rclpy.init(args=['--ros-args', '-p', 'scenario_file:=' + sys.argv[1]])
node = WorldNode(threading.Event())
out = {'missing': node.lengths.count(None), 'needs search': node.needs_search(),
       'scipy at start': 'scipy' in sys.modules}
out['lengths'] = [node._length(i, sc) for i, sc in enumerate(node.scenarios)]
node.keep_new_lengths()
node.destroy_node()
rclpy.try_shutdown()
print(json.dumps(out))
"""


def _world(ros_env, table: str) -> dict:
    env = {k: v for k, v in ros_env.items() if not k.startswith('COVERAGE_')}
    p = subprocess.run([sys.executable, '-c', _WORLD, str(SMOKE), table], env=env,
                       capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.splitlines()[-1])


def test_a_world_node_keeps_the_lengths_it_searched_and_the_next_one_reads_them(ros_env):
    from artplan_ros import code_cache

    table = f'shortest-test-{os.getpid()}-{time.monotonic_ns()}'
    searched = [shortest_path_length(s.grid, s.start, s.goal) for s in load_scenarios(SMOKE)]
    try:
        first = _world(ros_env, table)
        again = _world(ros_env, table)
    finally:
        path = code_cache._path(table, '', '.json')
        if path is not None:
            path.unlink(missing_ok=True)
    assert first == {'missing': len(searched), 'needs search': True, 'scipy at start': False,
                     'lengths': searched}
    assert again == {'missing': 0, 'needs search': False, 'scipy at start': False,
                     'lengths': searched}
