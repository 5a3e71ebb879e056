# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Where the package's installed data lives: share/<package>/ via the ament index.

`get_package_share_directory` is how every ROS 2 package finds its share
folder (config/, launch/). A source tree that was never built (no ament index
entry) falls back to the repository's own folders, so `python -m artplan_ros`
still runs from a plain checkout.
"""

from __future__ import annotations

from pathlib import Path

PACKAGE = 'artplan_ros'
_SOURCE_TREE = Path(__file__).resolve().parents[1]


def package_share(package: str = PACKAGE) -> Path | None:
    """share/<package> of the ament index, or None when the package is not installed."""
    from ament_index_python.packages import get_package_share_directory, PackageNotFoundError

    try:
        return Path(get_package_share_directory(package))
    except PackageNotFoundError:
        return None


def share_file(*parts: str) -> Path | None:
    """share/artplan_ros/<parts> if installed there, else the source tree's <parts>, else None."""
    for root in (package_share(), _SOURCE_TREE):
        if root is not None and root.joinpath(*parts).exists():
            return root.joinpath(*parts)
    return None


def msg_share_dir() -> Path | None:
    """Return the artplan_msgs .msg folder: share/artplan_msgs/msg, else the source tree's."""
    root = package_share('artplan_msgs')
    for cand in ((root / 'msg') if root is not None else None, _SOURCE_TREE / 'msg_defs' / 'msg'):
        if cand is not None and cand.is_dir():
            return cand
    return None


def default_params_file() -> Path | None:
    """Return config/artplan.yaml, the parameters every node gets (share/ or the source tree)."""
    return share_file('config', 'artplan.yaml')
