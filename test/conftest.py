"""Shared fixtures: an isolated ROS domain per test, localhost-only discovery."""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
# Domain ids Fast DDS can use on Linux without port clashes: 0-101 and 215-232.
_DOMAIN_IDS = [*range(1, 102), *range(215, 233)]
_LOCK_DIR = Path(os.environ.get("ARTPLAN_DOMAIN_LOCKS", "/tmp/artplan-domain-locks"))


def allocate_domain_id() -> tuple[int, object]:
    """Reserve a ROS_DOMAIN_ID no other test process holds (flock on a file per id)."""
    _LOCK_DIR.mkdir(parents=True, exist_ok=True)
    start = (os.getpid() * 7) % len(_DOMAIN_IDS)
    for i in range(len(_DOMAIN_IDS)):
        domain = _DOMAIN_IDS[(start + i) % len(_DOMAIN_IDS)]
        handle = open(_LOCK_DIR / f"{domain}.lock", "w")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        return domain, handle
    raise RuntimeError("no free ROS_DOMAIN_ID left for this test")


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
