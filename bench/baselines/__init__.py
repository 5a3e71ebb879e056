# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Baseline planners implemented from their published descriptions (not from the product)."""

from dataclasses import dataclass, field


@dataclass
class PathRun:
    """One run of a baseline: success and the path in cells, the start included."""

    reached_goal: bool
    path: list = field(default_factory=list)

    @property
    def path_length(self) -> int:
        return len(self.path) - 1

    @property
    def moves(self) -> int:
        """Baselines move one cell per command."""
        return self.path_length
