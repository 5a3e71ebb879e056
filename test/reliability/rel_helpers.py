# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Node processes and an in-test rclpy probe for the reliability tests (real Fast DDS)."""

from __future__ import annotations

import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from typing import Callable

from ros_helpers import call_until_answered

REPO = Path(__file__).resolve().parents[2]


def piped(module: str, *args: str, env: dict | None = None) -> subprocess.Popen:
    """`python -m <module> <args>` from the repository, its output piped, no stdin."""
    return subprocess.Popen([sys.executable, '-m', module, *args], env=env, cwd=REPO, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            stdin=subprocess.DEVNULL)


class NodeProc:
    """One artplan node program as a separate process; its output goes to a log file."""

    def __init__(
        self,
        name: str,
        log_dir: Path,
        params: dict | None = None,
        env: dict | None = None,
        args: list[str] | None = None,
        ros_args: list[str] | None = None,
        tag: str = '',
    ):
        self.name = name
        self.log = Path(log_dir) / f'{name}{tag}.log'
        argv = [sys.executable, '-m', f'artplan_ros.nodes.{name}', *(args or []), '--ros-args']
        for k, v in (params or {}).items():
            argv += ['-p', f'{k}:={_ros_value(v)}']
        argv += list(ros_args or [])
        run_env = dict(os.environ if env is None else env)
        run_env.update(PYTHONUNBUFFERED='1', RCUTILS_LOGGING_BUFFERED_STREAM='0',
                       RCUTILS_COLORIZED_OUTPUT='0')
        with open(self.log, 'ab') as out:
            self.proc = subprocess.Popen(
                argv,
                env=run_env,
                stdout=out,
                stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL,
                cwd=REPO,
                start_new_session=True,
            )

    @property
    def pid(self) -> int:
        return self.proc.pid

    def text(self) -> str:
        try:
            return self.log.read_text(encoding='utf-8', errors='replace')
        except OSError:
            return ''

    def wait_log(self, needle: str, timeout: float = 60.0, after: int = 0) -> str:
        """Wait until `needle` appears in the log (past offset `after`); the matching line."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            text = self.text()[after:]
            if needle in text:
                return next(line for line in text.splitlines() if needle in line)
            if self.proc.poll() is not None:
                text = self.text()[after:]
                if needle in text:
                    return next(line for line in text.splitlines() if needle in line)
                break
            time.sleep(0.1)
        raise AssertionError(f'{self.name}: {needle!r} not logged (exit code {self.proc.poll()}); '
                             f'log:\n{self.text()[-3000:]}')

    def wait_exit(self, timeout: float = 60.0) -> int:
        return self.proc.wait(timeout)

    def kill9(self) -> None:
        if self.proc.poll() is None:
            os.kill(self.proc.pid, signal.SIGKILL)
        self.proc.wait(10)

    def stop(self) -> int | None:
        """SIGTERM, then SIGKILL after 10 s; the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.kill9()
        return self.proc.returncode


def node_pid(module: str, marker: str) -> int | None:
    """Return the pid running `-m artplan_ros.nodes.<module>` whose command line has `marker`."""
    for entry in os.listdir('/proc'):
        if not entry.isdigit():
            continue
        try:
            with open(f'/proc/{entry}/cmdline', 'rb') as fh:
                argv = fh.read().decode(errors='replace').split('\0')
        except OSError:
            continue
        if f'artplan_ros.nodes.{module}' in argv and any(marker in a for a in argv):
            return int(entry)
    return None


def _ros_value(v) -> str:
    if isinstance(v, bool):
        return 'true' if v else 'false'
    return str(v)


class Probe:
    """An rclpy node inside the test process: publishes, subscribes, calls services."""

    def __init__(self, name: str = 'probe'):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        self.rclpy = rclpy
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx)
        self.node = rclpy.create_node(name, context=self.ctx)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.received: dict[str, list] = {}

    def subscribe(self, msg_type, topic: str, qos) -> list:
        box = self.received.setdefault(topic, [])
        self.node.create_subscription(msg_type, topic, box.append, qos)
        return box

    def spin_until(self, pred: Callable[[], bool], timeout: float = 30.0) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if pred():
                return True
            self.ex.spin_once(timeout_sec=0.05)
        return pred()

    def wait_matched(self, pub, timeout: float = 30.0) -> None:
        assert self.spin_until(lambda: pub.get_subscription_count() > 0, timeout), \
            f'nobody subscribes to {pub.topic_name}'

    def call(self, srv_type, name: str, request, timeout: float = 30.0):
        """Call a service (waiting for it); the response (AssertionError if none)."""
        client = self.node.create_client(srv_type, name)
        try:
            assert self.spin_until(client.service_is_ready,
                                   timeout), f'service {name} not available'
            return call_until_answered(self.spin_until, client, request, timeout)
        finally:
            self.node.destroy_client(client)

    def close(self) -> None:
        from artplan_ros.nodes.common import leaving_graph

        try:
            self.ex.shutdown(timeout_sec=1.0)
            # one participant at a time leaves the domain, as the nodes do (Fast DDS 2.14)
            with leaving_graph(self.ctx.get_domain_id(), self.node.get_logger()):
                self.node.destroy_node()
        finally:
            self.ctx.try_shutdown()
