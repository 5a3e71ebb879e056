# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The robot's frame on a map in metres: heading, cell <-> map-cell <-> metre conversions.

The paper assumes the goal lies in front of the robot (sec. 3.1: forward is
toward the goal side). On a map from the ROS ecosystem the goal may lie in any
direction, so an episode's robot starts facing the one of the four map axes
closest to the bearing of the goal (`heading_towards`), and everything the
core sees (WorkSpace, VisionSensor, Planner, the structure view and stored
plans) works on the *robot-frame grid*: the map turned so that the heading
points to row - 1. Moves stay robot-relative (lm/rm/fm/bm); turning the robot
frame back into map cells and metres (REP 103/105, frame ``map``) is this
module's job. Heading NORTH is the identity, so the inline 20x20 scenarios are
unchanged.

Map grids are (row, col) with row 0 at the top (largest y), as the scenario
format and ``convert.grid_to_occupancy`` have them.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

#: headings: quarter turns clockwise from north (+y); the value is np.rot90's k
NORTH, EAST, SOUTH, WEST = 0, 1, 2, 3
HEADING_NAMES = ('north', 'east', 'south', 'west')
#: yaw (REP 103: counter-clockwise from +x) of each heading
_YAW = (math.pi / 2, 0.0, -math.pi / 2, math.pi)


def heading_towards(start: tuple[int, int], goal: tuple[int, int]) -> int:
    """
    Return the map axis closest to the bearing from start to goal.

    The map axis closest to the bearing start -> goal (map cells); ties go to north/south,
    and north when start == goal (the paper's "goal in front").
    """
    dx = goal[1] - start[1]          # east
    dy = start[0] - goal[0]          # north (row 0 is the top)
    if abs(dy) >= abs(dx):
        return NORTH if dy >= 0 else SOUTH
    return EAST if dx > 0 else WEST


def to_robot_grid(map_grid: np.ndarray, heading: int) -> np.ndarray:
    """Return the map grid turned so that `heading` points to row - 1 (a contiguous copy)."""
    return np.ascontiguousarray(np.rot90(np.asarray(map_grid), int(heading) % 4))


def to_map_grid(robot_grid: np.ndarray, heading: int) -> np.ndarray:
    """Inverse of to_robot_grid."""
    return np.ascontiguousarray(np.rot90(np.asarray(robot_grid), -(int(heading) % 4)))


def to_robot_cell(
    cell: tuple[int, int], map_shape: tuple[int, int], heading: int
) -> tuple[int, int]:
    """Map cell (row, col) -> the same cell of to_robot_grid(map, heading)."""
    r, c = int(cell[0]), int(cell[1])
    h, w = map_shape
    k = int(heading) % 4
    if k == NORTH:
        return r, c
    if k == EAST:
        return w - 1 - c, r
    if k == SOUTH:
        return h - 1 - r, w - 1 - c
    return c, h - 1 - r


def to_map_cell(
    cell: tuple[int, int], map_shape: tuple[int, int], heading: int
) -> tuple[int, int]:
    """Robot-frame cell -> map cell (inverse of to_robot_cell)."""
    i, j = int(cell[0]), int(cell[1])
    h, w = map_shape
    k = int(heading) % 4
    if k == NORTH:
        return i, j
    if k == EAST:
        return j, w - 1 - i
    if k == SOUTH:
        return h - 1 - i, w - 1 - j
    return h - 1 - j, i


@dataclass(frozen=True)
class MapFrame:
    """
    Where a scenario's robot-frame grid sits in the map frame.

    resolution: metres per cell; origin_x/origin_y: metres of the map's lower-left
    corner (nav2 `origin`, yaw 0); map_shape: (rows, cols) of the map grid;
    heading: the robot's heading for this episode (NORTH..WEST).
    """

    resolution: float = 1.0
    origin_x: float = 0.0
    origin_y: float = 0.0
    map_shape: tuple[int, int] = (0, 0)
    heading: int = NORTH

    @property
    def yaw(self) -> float:
        return _YAW[self.heading % 4]

    def map_cell(self, robot_cell: tuple[int, int]) -> tuple[int, int]:
        return to_map_cell(robot_cell, self.map_shape, self.heading)

    def robot_cell(self, map_cell: tuple[int, int]) -> tuple[int, int]:
        return to_robot_cell(map_cell, self.map_shape, self.heading)

    def metres(self, robot_cell: tuple[int, int]) -> tuple[float, float]:
        """Centre (x, y) in metres in the map frame of a robot-frame cell."""
        r, c = self.map_cell(robot_cell)
        rows = self.map_shape[0]
        return (self.origin_x + (c + 0.5) * self.resolution,
                self.origin_y + (rows - 1 - r + 0.5) * self.resolution)

    def map_cell_at(self, x: float, y: float) -> tuple[int, int]:
        """Return the map cell (row, col) of the point (x, y) in metres (maybe off the map)."""
        col = int(math.floor((x - self.origin_x) / self.resolution))
        row = self.map_shape[0] - 1 - int(math.floor((y - self.origin_y) / self.resolution))
        return row, col

    def on_map(self, map_cell: tuple[int, int]) -> bool:
        return 0 <= map_cell[0] < self.map_shape[0] and 0 <= map_cell[1] < self.map_shape[1]

    def turned(self, heading: int) -> 'MapFrame':
        return MapFrame(
            self.resolution, self.origin_x, self.origin_y, self.map_shape, int(heading) % 4
        )
