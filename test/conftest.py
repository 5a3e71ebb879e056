# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Shared fixtures: an isolated ROS domain per test, node processes, rclpy client, lint paths."""

from __future__ import annotations

import os
from pathlib import Path

from artplan_ros.domains import allocate_domain_id  # noqa: F401 (used by helpers)
import pytest
from ros_helpers import Procs, RosClient

REPO = Path(__file__).resolve().parents[1]

# What the lint tests check: every Python file of the package, its tests, benchmarks and
# scripts (relative to REPO; build/, install/ and log/ of colcon are not sources).
LINT_PATHS = ('artplan_ros', 'bench', 'scripts', 'test', 'setup.py')


@pytest.fixture
def ros_env(monkeypatch) -> dict[str, str]:
    """
    Environment for ROS processes of one test: its own domain, localhost discovery.

    It is also applied to this process, so rclpy contexts created in the test
    join the same isolated domain.
    """
    domain, handle = allocate_domain_id()
    settings = {
        'ROS_DOMAIN_ID': str(domain),
        'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
        'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp',
        'PYTHONUNBUFFERED': '1',
    }
    for key, value in settings.items():
        monkeypatch.setenv(key, value)
    yield dict(os.environ)
    handle.close()


@pytest.hookimpl(wrapper=True, tryfirst=True)
def pytest_runtest_makereport(item, call):
    """Keep each phase's report on the test item, so fixtures know whether the test failed."""
    report = yield
    setattr(item, f'report_{report.when}', report)
    return report


@pytest.fixture
def procs(request, tmp_path, ros_env):
    """
    Node programs of one test (ros_helpers.Procs); every one is stopped in teardown.

    When the test failed, the end of each node's log is printed (the report's captured
    teardown output): a CI run's failure then shows what the nodes said.
    """
    group = Procs(tmp_path, ros_env)
    try:
        yield group
    finally:
        group.stop_all()
        report = getattr(request.node, 'report_call', None)
        if report is not None and report.failed:
            for proc in group.items:
                tail = proc.output().splitlines()[-30:]
                print(f'--- {proc.log.name} (last {len(tail)} lines) ---', *tail, sep='\n')


@pytest.fixture
def ros(ros_env):
    """Give an rclpy client (ros_helpers.RosClient) on the test's own domain; close it after."""
    client = RosClient()
    try:
        yield client
    finally:
        client.close()


@pytest.fixture
def lint_paths(monkeypatch) -> list[str]:
    """Return the paths a linter checks, run from the package root as `colcon test` does."""
    monkeypatch.chdir(REPO)
    return list(LINT_PATHS)
