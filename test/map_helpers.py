# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Maps for the graph tests: nav2 map files (core.mapfile) of core.generator's walls."""

from __future__ import annotations

from artplan_ros.core.generator import walls_map as walls_grid  # noqa: F401
from artplan_ros.core.mapfile import write_map_file


def write_nav2_map(folder, grid, name: str = 'map', resolution: float = 0.05, origin=(0.0, 0.0)):
    return write_map_file(folder, name, grid, resolution, origin)


def corner_xy(side: int, resolution: float, origin, corner: str) -> list[float]:
    """Centre (metres) of the cell one in from a corner: 'nw', 'ne', 'sw' or 'se'."""
    row = 1 if corner[0] == 'n' else side - 2
    col = 1 if corner[1] == 'w' else side - 2
    return [origin[0] + (col + 0.5) * resolution, origin[1] + (side - 1 - row + 0.5) * resolution]
