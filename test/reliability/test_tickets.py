# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
A test node forging commit_episode requests gets every one refused, with the reason, logged once.

Real recognizer process, real Fast DDS, a real knowledge file: only an honest
commit (the ticket of this run, phase and episode, the ticket's class, a path no
shorter than the Manhattan distance) is counted; a duplicate of it gets the first
answer and is not counted again; a request of another run is refused.
"""

from __future__ import annotations

from artplan_ros.core.generator import generate_smoke_set
from artplan_ros.core.persistence import load_state
import pytest
from rel_helpers import NodeProc, Probe

pytestmark = [pytest.mark.ros, pytest.mark.slow]

RUN = 'run_test_tickets'


def _view():
    from artplan_ros.convert import grid_to_occupancy
    from artplan_ros.core.vision import VisionSensor
    sc = generate_smoke_set()[0]
    return sc, grid_to_occupancy(VisionSensor().structure_view(sc.grid, sc.start))


def test_forged_commits_are_refused_and_an_honest_one_counts_once(ros_env, tmp_path):
    from artplan_msgs.srv import Classify, CommitEpisode

    know = tmp_path / 'robot.knowledge.json'
    node = NodeProc('recognizer', tmp_path, {
                    'knowledge_file': str(know), 'run_id': RUN}, env=ros_env)
    probe = Probe()
    try:
        sc, view = _view()
        (r0, c0), (r1, c1) = sc.start, sc.goal
        manhattan = abs(r0 - r1) + abs(c0 - c1)
        assert manhattan > 2
        req = Classify.Request(
            episode=0,
            robot='honest',
            view=view,
            learn=True,
            run_id=RUN,
            phase='run',
            start_row=r0,
            start_col=c0,
            goal_row=r1,
            goal_col=c1,
        )
        cls = probe.call(Classify, 'classify', req, timeout=120)
        assert cls.ok and cls.ticket != 0, cls.error
        klass = cls.recognition.class_id
        assert klass == 0

        def commit(**kw):
            base = {
                'episode': 0,
                'robot': 'honest',
                'class_id': klass,
                'has_plan': False,
                'path_length': manhattan,
                'reached_goal': True,
                'run_id': RUN,
                'phase': 'run',
                'ticket': cls.ticket,
            }
            return probe.call(
                CommitEpisode, 'commit_episode', CommitEpisode.Request(**{**base, **kw})
            )

        forgeries = {    # what the probe sends -> words of the refusal
            'class -1, no ticket': ({'class_id': -1, 'ticket': 0}, 'stale ticket: ticket 0 is not '
                                                                   'open'),
            'invented ticket': ({'ticket': cls.ticket ^ 0x5A5A}, 'is not open'),
            'path_length 1': ({'path_length': 1}, f'shorter than the Manhattan distance '
                                                  f'{manhattan}'),
            'another class': ({'class_id': -1}, f'class -1 is not the class {klass} the ticket '
                                                f'recognised'),
            'another episode': ({'episode': 5}, 'was given to episode 0, not 5'),
            'another phase': ({'phase': 'test'}, "was given to phase 'run', not 'test'"),
            'another robot': ({'robot': 'thief'}, "was given to robot 'honest', not 'thief'"),
            'another run': ({'run_id': 'run_other'}, "request of run 'run_other' refused"),
        }
        for what, (kw, words) in forgeries.items():
            mark = len(node.text())
            resp = commit(**kw)
            assert not resp.ok, f'{what}: accepted'
            assert words in resp.error, (what, resp.error)
            logged = (
                "dropped commit_episode of run 'run_other'" if what == 'another run' else words
            )
            node.wait_log(logged, after=mark, timeout=10)
        text = node.text()
        # each forgery logged exactly once (the other-run one as a dropped request)
        assert text.count('rejected commit_episode') == len(forgeries) - 1, text[-3000:]
        assert text.count("dropped commit_episode of run 'run_other'") == 1, text[-3000:]
        assert not know.exists(), 'a forged commit was saved'

        honest = commit()
        assert honest.ok and not honest.duplicate, honest.error
        again = commit()                          # a respawned planner's repeat: the first answer
        assert again.ok and again.duplicate
        assert (again.knowledge_level, again.n_classes) == (
            honest.knowledge_level, honest.n_classes)
        assert load_state(know)['episodes'] == 1  # counted once
        # the episode is closed: classifying it again (learning it twice) is refused
        late = probe.call(Classify, 'classify', req)
        assert not late.ok and 'episode 0 of this run and phase is already committed' in late.error
    finally:
        probe.close()
        node.stop()


def test_a_classify_asking_for_a_commit_first_is_refused_until_that_commit_is_in(
        ros_env, tmp_path):
    """Classify.commit_first: refused as 'commit pending' (ticket kept) until that commit."""
    from artplan_msgs.srv import Classify, CommitEpisode

    node = NodeProc('recognizer', tmp_path, {'run_id': RUN}, env=ros_env)
    probe = Probe()
    try:
        sc, view = _view()
        (r0, c0), (r1, c1) = sc.start, sc.goal

        def classify(episode: int, commit_first: int):
            return probe.call(Classify, 'classify', Classify.Request(
                episode=episode, robot='r', view=view, learn=True, run_id=RUN, phase='run',
                start_row=r0, start_col=c0, goal_row=r1, goal_col=c1,
                commit_first=commit_first), timeout=120)

        first = classify(0, -1)
        assert first.ok, first.error
        early = classify(1, 0)                 # came before episode 0's commit
        assert not early.ok and early.error.startswith('commit pending'), early.error
        assert 'episode 0 of this run and phase is not committed yet' in early.error
        node.wait_log('came before the commit of episode 0', timeout=10)
        # the refused request replaced no ticket: episode 0's commit is still honoured
        done = probe.call(CommitEpisode, 'commit_episode', CommitEpisode.Request(
            episode=0, robot='r', class_id=first.recognition.class_id, has_plan=False,
            path_length=abs(r0 - r1) + abs(c0 - c1), reached_goal=True, run_id=RUN,
            phase='run', ticket=first.ticket))
        assert done.ok and not done.duplicate, done.error
        again = classify(1, 0)
        assert again.ok, again.error
        assert again.ticket not in (0, first.ticket)
    finally:
        probe.close()
        node.stop()
