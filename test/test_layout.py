"""The colcon install has the layout `ros2 run artplan_ros <name>` resolves."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from conftest import REPO

EXECUTABLES = ["world", "vision", "planner", "recognizer", "recorder", "bringup", "replay"]


def resolve_like_ros2run(package: str, executable: str) -> Path:
    """Find an executable the way ros2run does: ament index marker, then lib/<package>/<name>."""
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        if not prefix:
            continue
        marker = Path(prefix, "share", "ament_index", "resource_index", "packages", package)
        if marker.is_file():
            candidate = Path(prefix, "lib", package, executable)
            if candidate.is_file() and os.access(candidate, os.X_OK):
                return candidate
            raise FileNotFoundError(f"{package} found in {prefix} but no executable {executable}")
    raise FileNotFoundError(f"package {package} not on AMENT_PREFIX_PATH")


@pytest.mark.parametrize("name", EXECUTABLES)
def test_ros2_run_finds_every_executable(name):
    path = resolve_like_ros2run("artplan_ros", name)
    assert path == REPO / "install" / "lib" / "artplan_ros" / name
    assert path.read_text().startswith("#!"), "console script must have a shebang"


@pytest.mark.parametrize("name", EXECUTABLES + ["artplan"])
def test_venv_has_every_console_script(name):
    """The README's `.venv/bin/<name>`: pip's editable install puts each entry point there,
    run by the venv's Python."""
    import sys

    path = Path(sys.prefix) / "bin" / name
    assert path.is_file() and os.access(path, os.X_OK), f"{path} is missing (scripts/setup.sh)"
    text = path.read_text()
    module = "artplan_ros.cli" if name == "artplan" else f"artplan_ros.nodes.{name}"
    assert text.startswith(f"#!{sys.prefix}/bin/python") and f"from {module} import main" in text, text


def test_unknown_package_is_not_found():
    with pytest.raises(FileNotFoundError):
        resolve_like_ros2run("artplan_does_not_exist", "world")


def test_interface_package_is_indexed():
    prefixes = os.environ["AMENT_PREFIX_PATH"].split(os.pathsep)
    hits = [p for p in prefixes
            if Path(p, "share/ament_index/resource_index/packages/artplan_msgs").is_file()]
    assert hits, "artplan_msgs is not in the ament index of any prefix"
    assert Path(hits[0], "share/artplan_msgs/msg/SensorFlags.msg").is_file()
