# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Thin rclpy nodes around the core library, one module per node."""
