"""Shared fixtures: an isolated ROS domain per test, localhost-only discovery."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from artplan_ros.domains import allocate_domain_id  # noqa: F401 (used by helpers)

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture
def ros_env(monkeypatch) -> dict[str, str]:
    """Environment for ROS processes of one test: its own domain, localhost discovery.

    It is also applied to this process, so rclpy contexts created in the test
    join the same isolated domain.
    """
    domain, handle = allocate_domain_id()
    settings = {
        "ROS_DOMAIN_ID": str(domain),
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
        "RMW_IMPLEMENTATION": "rmw_fastrtps_cpp",
        "PYTHONUNBUFFERED": "1",
    }
    for key, value in settings.items():
        monkeypatch.setenv(key, value)
    yield dict(os.environ)
    handle.close()
