# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Errors that several layers raise (convert, nodes, CLI): one ROS-free module.

`convert.py` refuses a malformed message with BadInput and the nodes log it;
a node that cannot start raises StartupError and exits 2. Keeping them here
(no rclpy import) lets the conversion layer raise them without importing the
node plumbing.
"""

from __future__ import annotations


class StartupError(Exception):
    """A node cannot start (bad parameter, unreadable file): exit code 2, no traceback."""


class BadInput(ValueError):
    """A message or request that a callback refuses; logged, the node keeps serving."""
