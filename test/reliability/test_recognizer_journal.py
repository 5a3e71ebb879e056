# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
A recognizer SIGKILLed right after it acknowledged a commit restarts with that commit's learning.

Real recognizer processes, real Fast DDS, a real knowledge file and its journal
(core/journal.py): the commit lives only in the journal when the process dies,
and the restarted node has it (its ledger, network, plans and k); a torn last
journal record is reported in the node's log and the records before it are kept.
"""

from __future__ import annotations

import re

from artplan_ros.core.generator import generate_smoke_set
from artplan_ros.core.persistence import (decode_state, first_difference, journal_path,
                                          load_state)
import pytest
from rel_helpers import NodeProc, Probe

pytestmark = [pytest.mark.ros, pytest.mark.slow]

RUN = 'run_test_journal'


def _episode(probe: Probe, episode: int):
    """Classify and commit one episode as a planner would; the commit's answer."""
    from artplan_msgs.srv import Classify, CommitEpisode
    from artplan_ros.convert import grid_to_occupancy
    from artplan_ros.core.vision import VisionSensor

    sc = generate_smoke_set()[episode % 4]
    view = grid_to_occupancy(VisionSensor().structure_view(sc.grid, sc.start))
    (r0, c0), (r1, c1) = sc.start, sc.goal
    cls = probe.call(Classify, 'classify', Classify.Request(
        episode=episode, robot='r', view=view, learn=True, run_id=RUN, phase='run',
        start_row=r0, start_col=c0, goal_row=r1, goal_col=c1, commit_first=-1), timeout=120)
    assert cls.ok, cls.error
    req = CommitEpisode.Request(
        episode=episode, robot='r', class_id=cls.recognition.class_id, has_plan=False,
        path_length=abs(r0 - r1) + abs(c0 - c1) + 2, reached_goal=True, run_id=RUN,
        phase='run', ticket=cls.ticket, result_json=f'{{"index": {episode}}}')
    return req, probe.call(CommitEpisode, 'commit_episode', req)


def _committed(probe: Probe) -> list[int]:
    from artplan_msgs.srv import Resume
    res = probe.call(Resume, 'resume', Resume.Request(run_id=RUN, robot='r', phase='run'),
                     timeout=120)
    assert res.ok, res.error
    return list(res.committed)


def _fresh(probe: Probe) -> Probe:
    """Return a new probe: the old one still knows the killed node's services for a while."""
    probe.close()
    return Probe()


def test_a_recognizer_killed_right_after_acknowledging_a_commit_restarts_with_it(
        ros_env, tmp_path):
    from artplan_msgs.srv import CommitEpisode

    know = tmp_path / 'robot.knowledge.json'
    params = {'knowledge_file': str(know), 'run_id': RUN}
    node = NodeProc('recognizer', tmp_path, params, env=ros_env)
    again = None
    probe = Probe()
    try:
        answers = []
        for episode in range(3):
            req, resp = _episode(probe, episode)
            assert resp.ok and not resp.duplicate and not resp.error, resp.error
            answers.append((req, resp))
        node.kill9()                              # right after the third acknowledgment
        # the file's last full save is the first commit's; the journal holds the other two
        assert decode_state(know.read_bytes())['episodes'] == 1
        assert journal_path(know).exists()
        held = load_state(know)
        assert held['episodes'] == 3
        assert held['runs'][RUN]['r|run']['committed'] == [0, 1, 2]

        # the old probe leaves before the new node joins: a node destroyed while Fast DDS
        # matches a joining participant's endpoints once crashed the test process (SIGSEGV
        # in rmw destroy_node, a fresh-clone run of 2026-12-17)
        probe = _fresh(probe)
        again = NodeProc('recognizer', tmp_path, params, env=ros_env, tag='-restarted')
        assert _committed(probe) == [0, 1, 2]
        req, first = answers[-1]
        dup = probe.call(CommitEpisode, 'commit_episode', req)
        assert dup.ok and dup.duplicate, dup.error
        assert (dup.stored, dup.knowledge_level, dup.n_classes) == (
            first.stored, first.knowledge_level, first.n_classes)
        line = again.wait_log('loaded knowledge from')
        assert re.search(rf"{first.n_classes} classes, \d+ plans, {held['episodes']} episodes",
                         line), line            # read by graph._episodes_loaded
        # the restart wrote the journal's records into the file: the same state, whole
        assert not journal_path(know).exists()
        d = first_difference(decode_state(know.read_bytes()), held)
        assert d is None, d
    finally:
        probe.close()
        node.stop()
        if again is not None:
            again.stop()


def test_a_torn_last_journal_record_is_reported_and_the_records_before_it_kept(
        ros_env, tmp_path):
    know = tmp_path / 'robot.knowledge.json'
    params = {'knowledge_file': str(know), 'run_id': RUN}
    node = NodeProc('recognizer', tmp_path, params, env=ros_env)
    again = None
    probe = Probe()
    try:
        for episode in range(3):
            _, resp = _episode(probe, episode)
            assert resp.ok and not resp.error, resp.error
        node.kill9()
        jp = journal_path(know)
        whole = jp.read_bytes()
        last = whole.rstrip(b'\n').rfind(b'\n') + 1
        jp.write_bytes(whole[:last + (len(whole) - last) // 3])   # a write cut short
        probe = _fresh(probe)                       # before the new node joins (above)
        again = NodeProc('recognizer', tmp_path, params, env=ros_env, tag='-restarted')
        assert _committed(probe) == [0, 1]
        line = again.wait_log('cut short and is ignored')
        assert str(jp) in line and 'record 2 is incomplete' in line, line
        assert 'the 1 record(s) before it are kept' in line, line
        assert load_state(know)['episodes'] == 2
    finally:
        probe.close()
        node.stop()
        if again is not None:
            again.stop()
