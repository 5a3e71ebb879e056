# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Goals the way ROS users send them: the planner's `navigate` action and `goal_pose` topic.

`GoalServer` is the planner node's front door in goal mode (`serve_goals`):
an `artplan_msgs/action/Navigate` server (goal = PoseStamped, like nav2's
NavigateToPose) and a `geometry_msgs/PoseStamped` subscription on `goal_pose`
(what RViz's "2D Goal Pose" tool publishes). It only queues goals; the
planner's driver loop runs each as one episode (core calls in the order of a
scenario episode, so recognition, the plan library and k are used and updated
as in a scenario run) and asks `interrupt()` between steps: a newer goal
preempts the running one (it ends aborted with reason ``preempted``), a cancel
request stops the robot (reason ``canceled``).

The action's execute callback is a coroutine that waits for the driver loop to
hand it the result, so the executor is never blocked.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

from artplan_msgs.action import Navigate
from artplan_ros.nodes.common import QOS_STEP
from geometry_msgs.msg import PoseStamped
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.task import Future

PREEMPTED, CANCELED = 'preempted', 'canceled'


@dataclass(eq=False)
class Goal:
    """One goal: its pose, the action goal handle (None for goal_pose), the result's future."""

    pose: PoseStamped
    handle: object = None
    done: Future = field(default_factory=Future)

    @property
    def cancel_requested(self) -> bool:
        return self.handle is not None and self.handle.is_cancel_requested

    def feedback(self, fb: Navigate.Feedback) -> None:
        if self.handle is not None and self.handle.is_active:
            self.handle.publish_feedback(fb)

    def finish(self, result: Navigate.Result) -> None:
        """Hand the result to the action's execute coroutine (a goal_pose goal just ends)."""
        if not self.done.done():
            self.done.set_result(result)


class GoalServer:
    """Queues goals from the `navigate` action and `goal_pose`; the newest one wins."""

    def __init__(self, node, frame_id: str = 'map') -> None:
        self.node = node
        self.frame_id = frame_id
        self.pending: Goal | None = None      # the next goal to run
        self.active: Goal | None = None       # the goal whose episode is running
        self._goals: dict[bytes, Goal] = {}
        self.server = ActionServer(
            node, Navigate, 'navigate', execute_callback=self._execute,
            goal_callback=self._on_goal, handle_accepted_callback=self._on_accepted,
            cancel_callback=lambda _handle: CancelResponse.ACCEPT)
        node.create_subscription(PoseStamped, 'goal_pose', self._on_goal_pose, QOS_STEP)

    # --- intake ------------------------------------------------------------------
    def check(self, pose: PoseStamped) -> str:
        """Why a goal pose is refused ('' if it is fine)."""
        if pose.header.frame_id not in ('', self.frame_id):
            return (f'goal frame {pose.header.frame_id!r} is not {self.frame_id!r} '
                    '(no TF here: give the goal in the map frame)')
        p = pose.pose.position
        if not (math.isfinite(p.x) and math.isfinite(p.y)):
            return f'goal position ({p.x}, {p.y}) is not finite'
        return ''

    def _on_goal(self, request) -> GoalResponse:
        reason = self.check(request.pose)
        if reason:
            self.node.get_logger().error(f'rejected navigate goal: {reason}')
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _queue(self, goal: Goal) -> None:
        if self.pending is not None:           # a newer goal replaces one not started yet
            self.pending.finish(result(False, 0, None, PREEMPTED))
        self.pending = goal

    def _on_accepted(self, handle) -> None:
        goal = Goal(pose=handle.request.pose, handle=handle)
        self._goals[bytes(handle.goal_id.uuid)] = goal
        self._queue(goal)
        handle.execute()

    def _on_goal_pose(self, msg: PoseStamped) -> None:
        reason = self.check(msg)
        if reason:
            self.node.get_logger().error(f'rejected goal_pose: {reason}')
            return
        self._queue(Goal(pose=msg))

    async def _execute(self, handle):
        goal = self._goals.get(bytes(handle.goal_id.uuid))
        res = await goal.done
        self._goals.pop(bytes(handle.goal_id.uuid), None)
        if res.reason == CANCELED and handle.is_cancel_requested:
            handle.canceled()
        elif res.reached:
            handle.succeed()
        else:
            handle.abort()
        return res

    # --- for the driver loop -----------------------------------------------------------
    def take(self) -> Goal | None:
        goal, self.pending = self.pending, None
        self.active = goal
        return goal

    def interrupt(self) -> str:
        """'' to go on, else why the running goal must stop now (preempted / canceled)."""
        if self.pending is not None:
            return PREEMPTED
        if self.active is not None and self.active.cancel_requested:
            return CANCELED
        return ''


def result(reached: bool, path_length: int, path, reason: str) -> Navigate.Result:
    res = Navigate.Result(reached=bool(reached), path_length=int(path_length), reason=str(reason))
    if path is not None:
        res.path = path
    return res
