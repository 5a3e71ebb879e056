# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Helpers for tests that run real rclpy nodes over Fast DDS (no mocks).

- the `ros_env` fixture (test/conftest.py) gives each test its own
  ROS_DOMAIN_ID (a lock file per id, safe across pytest processes) with
  localhost-only discovery; `lease_domain()` takes one more (module fixtures);
- `Procs`: starts node programs as child processes (own process group, output
  to a log file) and stops every one: SIGTERM, then SIGKILL;
- `RosClient`: an rclpy context + node + executor in the test process, with a
  bounded `spin_until`.
The `procs` and `ros` fixtures that wrap the two live in test/conftest.py.
"""

from __future__ import annotations

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

REPO = Path(__file__).resolve().parents[1]
SMOKE = REPO / 'config' / 'scenarios' / 'smoke.yaml'
PARAMS_FILE = REPO / 'config' / 'artplan.yaml'


def lease_domain():
    """(domain id, lock handle) from conftest's allocator: one lock dir for every test process."""
    from conftest import allocate_domain_id
    return allocate_domain_id()


def ros_environment(domain_id: int) -> dict:
    """Environment for child processes on `domain_id` with localhost-only discovery."""
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               RMW_IMPLEMENTATION='rmw_fastrtps_cpp', PYTHONUNBUFFERED='1')
    env.pop('ROS_STATIC_PEERS', None)
    return env


def call_until_answered(spin_until, client, request, timeout: float, resend_after: float = 8.0):
    """
    Send `request` and return the first answer, sending it again while none comes.

    A server can take a request before it has matched this client's reply reader; Fast
    DDS then drops the answer ('client will not receive response'), so a client that
    never resends waits forever, as the planner's retry knows. Our services answer a
    repeated request as the first one. AssertionError when nothing answers in `timeout`.
    """
    deadline = time.monotonic() + timeout
    sent = []
    while time.monotonic() < deadline:
        sent.append(client.call_async(request))
        wait = min(resend_after, deadline - time.monotonic())
        if spin_until(lambda: any(f.done() for f in sent), wait):
            break
    done = [f for f in sent if f.done()]
    for fut in sent:
        if not fut.done():
            client.remove_pending_request(fut)
    assert done, f'no answer from {client.srv_name} ({len(sent)} requests in {timeout:.0f} s)'
    return done[0].result()


class Proc:
    """One child process with its log file."""

    def __init__(self, name: str, popen: subprocess.Popen, log: Path):
        self.name, self.popen, self.log = name, popen, log

    @property
    def pid(self) -> int:
        return self.popen.pid

    def output(self) -> str:
        return self.log.read_text(errors='replace') if self.log.exists() else ''

    def wait(self, timeout: float) -> int:
        return self.popen.wait(timeout)

    def signal(self, sig: int) -> None:
        if self.popen.poll() is None:
            self.popen.send_signal(sig)


class Procs:
    """Starts node programs; stop_all() ends every one (SIGTERM, then SIGKILL of the group)."""

    def __init__(self, log_dir: Path, env: dict):
        self.log_dir, self.env, self.items = log_dir, env, []

    def start(self, name: str, argv: list[str], env: dict | None = None) -> Proc:
        log = self.log_dir / f'{name}-{len(self.items)}.log'
        with open(log, 'wb') as out:
            p = subprocess.Popen(argv, env=env or self.env, stdout=out, stderr=subprocess.STDOUT,
                                 stdin=subprocess.DEVNULL, start_new_session=True, cwd=REPO)
        proc = Proc(name, p, log)
        self.items.append(proc)
        return proc

    def node(self, name: str, *ros_args: str, module: str | None = None, args: tuple = ()) -> Proc:
        """Python -m artplan_ros.nodes.<module or name> [args] --ros-args <ros_args>."""
        argv = [sys.executable, '-m', f'artplan_ros.nodes.{module or name}', *args]
        if ros_args:
            argv += ['--ros-args', *ros_args]
        return self.start(name, argv)

    def stop_all(self, timeout: float = 10.0) -> None:
        for p in self.items:
            p.signal(signal.SIGTERM)
        deadline = time.monotonic() + timeout
        for p in self.items:
            try:
                p.popen.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass
            if p.popen.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                p.popen.wait(5)


class RosClient:
    """rclpy in the test process: own context on the test's domain, one node, one executor."""

    def __init__(self, name: str = 'artplan_test'):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=int(os.environ['ROS_DOMAIN_ID']))
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, predicate, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return True
            self.executor.spin_once(timeout_sec=0.05)
        return bool(predicate())

    def call(self, client, request, timeout: float = 30.0):
        assert client.wait_for_service(
            timeout_sec=timeout), f'service {client.srv_name} not available'
        return call_until_answered(self.spin_until, client, request, timeout)

    def node_names(self) -> set[str]:
        return {n for n, _ns in self.node.get_node_names_and_namespaces()}

    def close(self) -> None:
        from artplan_ros.nodes.common import leaving_graph

        self.executor.shutdown(timeout_sec=1.0)
        # one participant at a time leaves the domain, as the nodes do (Fast DDS 2.14 hang)
        with leaving_graph(self.context.get_domain_id(), self.node.get_logger()):
            self.node.destroy_node()
        self.context.try_shutdown()
