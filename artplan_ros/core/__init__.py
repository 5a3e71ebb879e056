# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The ROS-free library: every algorithm of the paper, importable without ROS."""
