# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
A retried request gets the answer already sent.

A retried request (same robot, same episode, same content) gets the answer already sent,
so a lost reply never makes the recognizer learn or commit twice (a repeated commit is a
duplicate of a committed episode: the first answer). Real node, real Fast DDS.
"""

from __future__ import annotations

import numpy as np
import pytest
from ros_helpers import PARAMS_FILE

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_repeated_classify_and_commit_are_answered_from_the_cache(procs, ros):
    from artplan_msgs.srv import Classify, CommitEpisode
    from artplan_ros.convert import grid_to_occupancy

    node = procs.node('recognizer', '--params-file', str(PARAMS_FILE))
    view = np.zeros((20, 20), dtype=np.uint8)
    view[8, 5:14] = 1
    classify = ros.node.create_client(Classify, 'classify')
    commit = ros.node.create_client(CommitEpisode, 'commit_episode')

    def ask(robot):
        r = ros.call(
            classify,
            Classify.Request(episode=1, robot=robot, view=grid_to_occupancy(view), learn=True),
            90,
        )
        assert r.ok, (r.error, node.output()[-2000:])
        return r

    first_r, again_r = ask('r1'), ask('r1')
    first, again = first_r.recognition, again_r.recognition
    assert first.new_class and again.new_class and again.class_id == first.class_id, node.output(
    )[-2000:]
    assert again_r.ticket == first_r.ticket != 0  # the retry carries the same ticket
    # another robot: a real, second recognition
    assert ask('r2').recognition.new_class is False
    assert "repeated classify of robot 'r1' episode 1: sent the cached answer" in node.output()

    def done():
        r = ros.call(
            commit,
            CommitEpisode.Request(
                episode=1,
                robot='r1',
                class_id=first.class_id,
                has_plan=False,
                path_length=7,
                reached_goal=True,
                ticket=first_r.ticket,
            ),
        )
        assert r.ok, r.error
        return r.knowledge_level, r.n_classes, r.duplicate

    assert done()[:2] == done()[:2]
    assert "duplicate commit of robot 'r1' episode 1 (already committed): sent the first answer" \
        in node.output()
