# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The nodes of one domain leave the DDS graph one at a time (common.leaving_graph).

Fast DDS 2.14 can hang for good when a participant is destroyed while it handles
another participant's leaving, so a stopping node destroys its participant only
while it holds its domain's leave lock. Here the test holds that lock: a real node
program that got SIGTERM waits (still alive, still in the graph) until the lock is
free, then exits 0; a holder that never lets go only delays it by LEAVE_WAIT.
"""

from __future__ import annotations

import fcntl
import os
import signal
import time

from artplan_ros.nodes.common import leave_lock_file, LEAVE_WAIT

WAITING = 'waiting for another node of domain'


def _hold_leave_lock(domain: int) -> int:
    fd = os.open(leave_lock_file(domain), os.O_RDONLY | os.O_CREAT, 0o666)
    fcntl.flock(fd, fcntl.LOCK_EX)
    return fd


def _started_and_signalled(procs, ros):
    """Start vision (debug log level: the wait is a debug line), see it in the graph, SIGTERM."""
    node = procs.node('vision', '--log-level', 'vision:=debug')
    assert ros.spin_until(lambda: 'vision' in ros.node_names(), 90), node.output()
    node.signal(signal.SIGTERM)
    deadline = time.monotonic() + 60
    while WAITING not in node.output() and node.popen.poll() is None \
            and time.monotonic() < deadline:
        time.sleep(0.05)
    return node


def test_a_stopping_node_waits_until_no_other_node_of_its_domain_is_leaving(procs, ros, ros_env):
    fd = _hold_leave_lock(int(ros_env['ROS_DOMAIN_ID']))
    try:
        node = _started_and_signalled(procs, ros)
        assert WAITING in node.output(), node.output()
        # it has not destroyed its participant: still running and still in the graph
        assert node.popen.poll() is None, node.output()
        assert 'vision' in ros.node_names()
    finally:
        os.close(fd)                                    # the other node has left
    assert node.wait(30) == 0, node.output()
    assert ros.spin_until(lambda: 'vision' not in ros.node_names(), 30)
    assert 'leaving anyway' not in node.output()


def test_a_holder_that_never_leaves_only_delays_the_stop(procs, ros, ros_env):
    fd = _hold_leave_lock(int(ros_env['ROS_DOMAIN_ID']))
    try:
        node = _started_and_signalled(procs, ros)
        assert WAITING in node.output(), node.output()
        assert node.wait(LEAVE_WAIT + 30) == 0, node.output()
    finally:
        os.close(fd)
    assert f'did not leave within {LEAVE_WAIT:.1f} s; leaving anyway' in node.output()
