# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Conversions between artplan_msgs / standard ROS messages and the core's types.

The nodes call only these functions to cross the ROS boundary, so every
message a node receives is validated in one place: a malformed message raises
`BadInput` naming the problem, and the node logs it and keeps serving.

Grid convention: core grids are (row, col) with row 0 at the top (the goal
side). An OccupancyGrid's data starts at the origin and grows in +y, so grid
row r is stored as occupancy row (rows - 1 - r): the map looks right in RViz
(goal up) and cell (r, c) has its centre at x = (c + 0.5) * res,
y = (rows - 1 - r + 0.5) * res. Obstacles are 100, free cells 0; on input any
value >= 50 is an obstacle and -1 (unknown) is free, except where a map comes
from another stack (`unknown_is_obstacle`: the world's map_source:=topic and
the vision node, so both read an external map alike).

Map-file episodes (core.mapframe) keep the map's resolution and origin and turn
the robot-frame cells of the ring into metres with `frame_pose`.
"""

from __future__ import annotations

from array import array
import math

from artplan_msgs.msg import ActionPlan as ActionPlanMsg
from artplan_msgs.msg import EpisodeResult as EpisodeResultMsg
from artplan_msgs.msg import Move as MoveMsg
from artplan_msgs.msg import MoveResult as MoveResultMsg
from artplan_msgs.msg import Recognition as RecognitionMsg
from artplan_msgs.msg import SensorFlags as SensorFlagsMsg
from artplan_ros.core.types import (Direction, EpisodeResult, Move, MoveOutcome, Recognition,
                                    SensorReading)
from artplan_ros.errors import BadInput
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid
import numpy as np

#: the largest grid side accepted from a message (the scenario format's limit)
MAX_GRID_SIDE = 1024
#: quaternion (z, w) of yaw = +90 deg: the robot faces forward, toward the goal (+y)
_FORWARD_Z, _FORWARD_W = math.sin(math.pi / 4), math.cos(math.pi / 4)


# ---------------------------------------------------------------------------
# grids


def grid_to_occupancy(grid: np.ndarray, *, frame_id: str = 'map', resolution: float = 1.0,
                      stamp=None, msg: OccupancyGrid | None = None,
                      origin: tuple[float, float] = (0.0, 0.0)) -> OccupancyGrid:
    """Binary (row, col) grid -> OccupancyGrid (0 free, 100 obstacle, goal side up)."""
    g = np.asarray(grid)
    rows, cols = g.shape
    out = msg if msg is not None else OccupancyGrid()
    out.header.frame_id = frame_id
    if stamp is not None:
        out.header.stamp = stamp
        out.info.map_load_time = stamp
    out.info.resolution = float(resolution)
    out.info.width = int(cols)
    out.info.height = int(rows)
    out.info.origin.orientation.w = 1.0
    out.info.origin.position.x, out.info.origin.position.y = float(origin[0]), float(origin[1])
    cells = np.where(g[::-1] != 0, 100, 0).astype(np.int8)
    out.data = array('b', cells.tobytes())
    return out


def view_to_msg(view: np.ndarray, robot: tuple[int, int], **kwargs) -> OccupancyGrid:
    """
    Convert a structure view to an OccupancyGrid in the robot's frame.

    A structure view -> OccupancyGrid in the robot's frame: the origin puts the robot's cell
    `robot` (row, col) at (0, 0), so a reader finds where the robot is (view_robot_cell).
    """
    msg = grid_to_occupancy(view, **kwargs)
    res = msg.info.resolution
    msg.info.origin.position.x = -float(robot[1]) * res
    msg.info.origin.position.y = -float(msg.info.height - 1 - robot[0]) * res
    return msg


def view_robot_cell(msg: OccupancyGrid) -> tuple[int, int]:
    """(row, col) of the robot in a structure view made by view_to_msg."""
    res = float(msg.info.resolution)
    col = int(round(-msg.info.origin.position.x / res))
    row = int(msg.info.height) - 1 - int(round(-msg.info.origin.position.y / res))
    return row, col


def occupancy_to_grid(msg: OccupancyGrid, *, max_side: int = MAX_GRID_SIDE,
                      unknown_is_obstacle: bool = False) -> np.ndarray:
    """
    Convert an OccupancyGrid to a uint8 (row, col) grid; BadInput if malformed.

    OccupancyGrid -> uint8 (row, col) grid (1 = obstacle; -1 too with `unknown_is_obstacle`);
    BadInput if malformed.
    """
    w, h = int(msg.info.width), int(msg.info.height)
    if w < 1 or h < 1:
        raise BadInput(f'occupancy grid is empty ({w} x {h})')
    if w > max_side or h > max_side:
        raise BadInput(f'occupancy grid {w} x {h} exceeds the limit of {max_side} cells a side')
    res = float(msg.info.resolution)
    if not math.isfinite(res) or res <= 0.0:
        raise BadInput(f'occupancy grid resolution must be a positive finite number, got {res}')
    data = (
        np.frombuffer(memoryview(msg.data).cast('B'), dtype=np.int8)
        if isinstance(msg.data, array)
        else np.asarray(msg.data, dtype=np.int16)
    )
    if data.size != w * h:
        raise BadInput(
            f'occupancy grid data has {data.size} cells, width x height is {w} x {h} = {w * h}')
    if data.size and (int(data.min()) < -1 or int(data.max()) > 100):
        raise BadInput(
            f'occupancy grid values must be -1..100, found {int(data.min())}..{int(data.max())}')
    cells = data.reshape(h, w)[::-1]
    blocked = (cells >= 50) | (cells == -1) if unknown_is_obstacle else cells >= 50
    return blocked.astype(np.uint8)


def occupancy_frame(msg: OccupancyGrid):
    """
    Return an OccupancyGrid's map frame (core.mapframe.MapFrame, heading north).

    The map frame (core.mapframe.MapFrame, heading north) of an OccupancyGrid; BadInput for a
    rotated origin (only maps whose axes are the frame's axes are work spaces).
    """
    from artplan_ros.core.mapframe import MapFrame
    q = msg.info.origin.orientation
    if abs(q.x) > 1e-9 or abs(q.y) > 1e-9 or abs(q.z) > 1e-9:
        raise BadInput(
            'occupancy grid origin is rotated; only an unrotated origin (yaw 0) is supported')
    o = msg.info.origin.position
    if not (math.isfinite(o.x) and math.isfinite(o.y)):
        raise BadInput(f'occupancy grid origin must be finite, got ({o.x}, {o.y})')
    return MapFrame(float(msg.info.resolution), float(o.x), float(o.y),
                    (int(msg.info.height), int(msg.info.width)))


def frame_pose(frame, cell: tuple[int, int], *, frame_id: str = 'map', stamp=None,
               msg: PoseStamped | None = None) -> PoseStamped:
    """
    Convert a robot-frame cell of a map-frame episode to a PoseStamped in metres.

    Robot-frame cell of a map-frame episode -> PoseStamped in metres, facing the heading.
    For heading north, origin 0 this is exactly cell_to_pose.
    """
    out = msg if msg is not None else PoseStamped()
    out.header.frame_id = frame_id
    if stamp is not None:
        out.header.stamp = stamp
    out.pose.position.x, out.pose.position.y = frame.metres(cell)
    yaw = frame.yaw
    out.pose.orientation.z, out.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return out


def event_frame(ev):
    """Return the MapFrame of an EpisodeEvent (None when the event carries no resolution)."""
    from artplan_ros.core.mapframe import MapFrame
    if not ev.resolution > 0:
        return None
    shape = (int(ev.rows), int(ev.cols)) if ev.heading % 2 == 0 else (int(ev.cols), int(ev.rows))
    return MapFrame(
        float(ev.resolution), float(ev.origin_x), float(ev.origin_y), shape, int(ev.heading) % 4
    )


def cell_to_pose(
    cell: tuple[int, int],
    rows: int,
    *,
    resolution: float = 1.0,
    frame_id: str = 'map',
    stamp=None,
    msg: PoseStamped | None = None,
) -> PoseStamped:
    """Cell (row, col) -> PoseStamped at the cell centre, facing forward (toward the goal)."""
    out = msg if msg is not None else PoseStamped()
    out.header.frame_id = frame_id
    if stamp is not None:
        out.header.stamp = stamp
    out.pose.position.x = (cell[1] + 0.5) * resolution
    out.pose.position.y = (rows - 1 - cell[0] + 0.5) * resolution
    out.pose.orientation.z = _FORWARD_Z
    out.pose.orientation.w = _FORWARD_W
    return out


def pose_to_cell(msg: PoseStamped, rows: int, *, resolution: float = 1.0) -> tuple[int, int]:
    """Return the cell (row, col) a PoseStamped lies in."""
    col = int(math.floor(msg.pose.position.x / resolution))
    row = rows - 1 - int(math.floor(msg.pose.position.y / resolution))
    return row, col


# ---------------------------------------------------------------------------
# the lock-step ring


def move_to_msg(move: Move, episode: int, step: int, msg: MoveMsg | None = None) -> MoveMsg:
    out = msg if msg is not None else MoveMsg()
    out.episode = int(episode)
    out.step = int(step)
    out.direction = int(move.direction)
    out.distance = int(move.distance)
    return out


def msg_to_move(msg: MoveMsg, *, max_distance: int = 65535) -> Move:
    """Move message -> core Move; BadInput for an unknown direction or a bad distance."""
    direction, distance = msg.direction, msg.distance
    if direction > 3:
        raise BadInput(
            f'move direction {direction} is unknown (0 forward, 1 backward, 2 left, 3 right)')
    if not 1 <= distance <= max_distance:
        raise BadInput(f'move distance {distance} is out of range 1..{max_distance}')
    return _move(direction, distance)


_MOVES: dict[tuple[int, int], Move] = {}


def _move(direction: int, distance: int) -> Move:
    """Return the Move of a checked direction and distance (immutable: one object per pair)."""
    key = (direction, distance)
    move = _MOVES.get(key)
    if move is None:
        if len(_MOVES) >= 4096:
            _MOVES.clear()
        move = _MOVES[key] = Move(Direction(direction), int(distance))
    return move


def msg_to_outcome(msg: MoveResultMsg) -> MoveOutcome:
    if msg.direction > 3 or msg.requested < 1 or msg.moved > msg.requested:
        raise BadInput(f'move result is inconsistent: direction {msg.direction}, '
                       f'requested {msg.requested}, moved {msg.moved}')
    return MoveOutcome(
        move=Move(Direction(msg.direction), int(msg.requested)),
        moved=int(msg.moved),
        collision=bool(msg.collision),
        position=(int(msg.row), int(msg.col)),
        reached_goal=bool(msg.reached_goal),
    )


def flags_to_step(m: SensorFlagsMsg) -> tuple[MoveOutcome, SensorReading]:
    """
    Return the move outcome vision forwards in SensorFlags (step >= 1) and the reading.

    BadInput for an inconsistent outcome. Both in one pass, each field read once: the
    planner takes them every lock-step step, and a message field is a Python property.
    """
    direction, requested, moved = m.direction, m.requested, m.moved
    if direction > 3 or requested < 1 or moved > requested:
        raise BadInput(f'sensor_flags step {m.step} carries an inconsistent move outcome: '
                       f'direction '
                       f'{direction}, requested {requested}, moved {moved}')
    position = (m.row, m.col)           # message ints: Python ints already
    outcome = MoveOutcome(_move(direction, requested), moved, m.collision, position,
                          m.reached_goal)
    return outcome, _reading(m, position)


def msg_to_reading(m: SensorFlagsMsg) -> SensorReading:
    return _reading(m, (int(m.row), int(m.col)))


def _reading(m: SensorFlagsMsg, position: tuple[int, int]) -> SensorReading:
    # positional, no int()/bool(): a message's int and bool fields are Python ints and bools
    # (the planner reads one every lock-step step)
    return SensorReading(position, m.front, m.left, m.right, m.back,
                         m.far_front, m.far_left, m.far_right, m.far_back,
                         m.free_front, m.free_left, m.free_right, m.free_back,
                         m.near_range, m.far_range)


# ---------------------------------------------------------------------------
# recognition, plans, results


def recognition_to_msg(r: Recognition, episode: int = 0,
                       msg: RecognitionMsg | None = None) -> RecognitionMsg:
    out = msg if msg is not None else RecognitionMsg()
    out.episode = int(episode)
    out.class_id = int(r.class_id)
    out.choice = float(r.choice)
    out.new_class = bool(r.new_class)
    out.n_classes = int(r.n_classes)
    out.learned = bool(r.learned)
    return out


def msg_to_recognition(m: RecognitionMsg) -> Recognition:
    return Recognition(
        class_id=int(m.class_id),
        choice=float(m.choice),
        new_class=bool(m.new_class),
        n_classes=int(m.n_classes),
        learned=bool(m.learned),
    )


def plan_to_msg(
    plan, class_id: int | None = None, msg: ActionPlanMsg | None = None
) -> ActionPlanMsg:
    """Core ActionPlan (or None: an empty plan) -> ActionPlan message."""
    out = msg if msg is not None else ActionPlanMsg()
    if plan is None:
        out.class_id = int(class_id if class_id is not None else -1)
        out.moves = []
        return out
    out.class_id = int(class_id if class_id is not None else plan.class_id)
    out.scenario = str(plan.scenario)
    out.moves = [move_to_msg(m, 0, i + 1) for i, m in enumerate(plan.moves)]
    out.total_reward = float(plan.total_reward)
    out.path_length = int(plan.path_length)
    out.uses = int(plan.uses)
    return out


def msg_to_plan(m: ActionPlanMsg):
    """Convert an ActionPlan message to a core ActionPlan; BadInput on a bad move or reward."""
    from artplan_ros.core.plans import ActionPlan
    if not math.isfinite(m.total_reward):
        raise BadInput(f'action plan total reward must be finite, got {m.total_reward}')
    return ActionPlan(
        moves=tuple(msg_to_move(x) for x in m.moves),
        total_reward=float(m.total_reward),
        class_id=int(m.class_id),
        scenario=str(m.scenario),
        uses=int(m.uses),
    )


_RESULT_FIELDS = ('phase', 'scenario', 'paradigm', 'reached_goal', 'stop_reason', 'path_length',
                  'moves', 'collisions', 'total_reward', 'class_id', 'new_class', 'used_plan',
                  'searched', 'knowledge_level', 'n_classes', 'shortest_path')


def result_to_msg(r: EpisodeResult, msg: EpisodeResultMsg | None = None) -> EpisodeResultMsg:
    out = msg if msg is not None else EpisodeResultMsg()
    out.index = int(r.index)
    for f in _RESULT_FIELDS:
        v = getattr(r, f)
        setattr(out, f, type(getattr(out, f))(v))
    return out


def msg_to_result(m: EpisodeResultMsg) -> EpisodeResult:
    """Convert an EpisodeResult message to the core one (without `extra`; see results_file)."""
    kw = {f: getattr(m, f) for f in _RESULT_FIELDS}
    return EpisodeResult(index=int(m.index), **kw)
