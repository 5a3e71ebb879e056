# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""artplan_ros: robot planning by reinforcement learning and a shadowed fuzzy ART network."""

__version__ = '0.1.0'
