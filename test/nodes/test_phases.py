# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Several phases on one graph: the experiment's one start, the knowledge switch, the schedule.

Real node processes over real Fast DDS and real knowledge files: one graph run of
the whole section-4 experiment gives the in-process engine's episodes and knowledge;
the recognizer's `switch_knowledge` refuses bad requests with the reason, keeps
running and keeps what it learned.
"""

from __future__ import annotations

import json
from pathlib import Path

from artplan_ros.core.persistence import first_difference, journal_path, load_state
from artplan_ros.errors import StartupError
import pytest

REPO = Path(__file__).resolve().parents[2]
SMOKE = REPO / 'config' / 'scenarios' / 'smoke.yaml'
RUN = 'run_test_switch'


def _episode_request(index: int = 0, robot: str = 'r1', phase: str = 'run'):
    """Return a classify request for the first smoke scenario's structure view."""
    from artplan_msgs.srv import Classify
    from artplan_ros.convert import grid_to_occupancy
    from artplan_ros.core.generator import generate_smoke_set
    from artplan_ros.core.vision import VisionSensor

    sc = generate_smoke_set()[0]
    view = grid_to_occupancy(VisionSensor().structure_view(sc.grid, sc.start))
    (r0, c0), (r1, c1) = sc.start, sc.goal
    return Classify.Request(episode=index, robot=robot, view=view, learn=True, run_id=RUN,
                            phase=phase, start_row=r0, start_col=c0, goal_row=r1, goal_col=c1)


@pytest.mark.ros
@pytest.mark.slow
def test_switch_knowledge_refuses_bad_requests_and_keeps_what_was_learned(procs, ros, tmp_path):
    from artplan_msgs.srv import Classify, CommitEpisode, Resume, SwitchKnowledge
    from artplan_ros.core.persistence import KnowledgeLock

    rec = procs.node('recognizer', '-p', f'run_id:={RUN}')
    switch = ros.node.create_client(SwitchKnowledge, 'switch_knowledge')
    classify = ros.node.create_client(Classify, 'classify')
    commit = ros.node.create_client(CommitEpisode, 'commit_episode')
    resume = ros.node.create_client(Resume, 'resume')

    def to(path='', source='', run_id=RUN):
        return ros.call(switch, SwitchKnowledge.Request(
            run_id=run_id, knowledge_file=str(path), knowledge_from=str(source)), timeout=120)

    def learn_one(index: int, phase: str = 'run'):
        req = _episode_request(index, phase=phase)
        cls = ros.call(classify, req, timeout=120)
        assert cls.ok, cls.error
        manhattan = abs(req.start_row - req.goal_row) + abs(req.start_col - req.goal_col)
        done = ros.call(commit, CommitEpisode.Request(
            episode=index, robot='r1', class_id=cls.recognition.class_id, has_plan=False,
            path_length=manhattan, reached_goal=True, run_id=RUN, phase=phase,
            ticket=cls.ticket))
        assert done.ok, done.error

    a, b = tmp_path / 'a.json', tmp_path / 'b.json'
    ok = to(a)
    assert ok.ok and not ok.loaded and ok.episodes == 0, ok.error
    again = to(a)            # the same request (a retry after a lost answer): the same answer
    assert (again.ok, again.loaded, again.episodes) == (True, False, 0), again.error
    assert load_state(a)['episodes'] == 0           # the phase's file exists from its start
    learn_one(0)
    assert load_state(a)['episodes'] == 1
    saved_a = a.read_bytes() + journal_path(a).read_bytes()    # the file and its journal
    state_a = load_state(a)

    corrupt = tmp_path / 'corrupt.json'
    corrupt.write_text('{"format": 1, "episodes": "many"}')
    locked = tmp_path / 'locked.json'
    holder = KnowledgeLock(locked).acquire()
    try:
        bad = {   # request -> words of the refusal
            'relative path': (('a.json', ''), 'must be absolute paths'),
            'no such directory': ((tmp_path / 'nowhere' / 'k.json', ''), 'does not exist'),
            'missing knowledge_from': ((b, tmp_path / 'missing.json'), 'no such file'),
            'corrupt file': ((corrupt, ''), str(corrupt)),
            'file in use': ((locked, ''), 'in use by'),
            'copy without a file': (('', a), 'needs a knowledge_file'),
        }
        for what, ((path, source), words) in bad.items():
            resp = to(path, source)
            assert not resp.ok, f'{what}: accepted'
            assert words in resp.error, (what, resp.error)
            assert rec.popen.poll() is None, f'{what}: the recognizer stopped'
        other = to(b, run_id='run_someone_else')
        assert not other.ok and 'run_someone_else' in other.error
    finally:
        holder.release()
    assert corrupt.read_text() == '{"format": 1, "episodes": "many"}'   # never overwritten
    assert not b.exists() and a.read_bytes() + journal_path(a).read_bytes() == saved_a
    # still on a.json, with its episode: the resume of its stream knows it
    res = ros.call(resume, Resume.Request(run_id=RUN, robot='r1', phase='run'))
    assert res.ok and list(res.committed) == [0]

    ok = to(b, a)                                   # b starts as a copy of a
    assert ok.ok and not ok.loaded and ok.episodes == 1, ok.error
    learn_one(0, phase='test')
    # a is whole now (written at the switch) and what it learned is unchanged
    assert load_state(b)['episodes'] == 2 and not journal_path(a).exists()
    assert first_difference(load_state(a), state_a) is None
    back = to(a, b)                                 # a exists: loaded as it is, not copied
    assert back.ok and back.loaded and back.episodes == 1, back.error
    assert to(a).ok                                 # a repeated request changes nothing
    assert load_state(a)['episodes'] == 1 and load_state(b)['episodes'] == 2

    assert to('').ok                                # memory only, fresh
    learn_one(1)
    lost = to(tmp_path / 'c.json')
    assert not lost.ok and 'in memory only and would be lost' in lost.error
    assert rec.popen.poll() is None


def test_schedule_file_errors_name_the_file_and_the_problem(tmp_path):
    from artplan_ros.nodes.schedule import PhaseSpec, read_schedule, write_schedule

    good = [PhaseSpec('one', 'train', 0, 3, 1, '/k/a.json', '', '/r/a.jsonl'),
            PhaseSpec('two', 'test', 3, 5, 1, '/k/b.json', '/k/a.json', '/r/b.jsonl')]
    path = write_schedule(tmp_path / 's.json', good)
    assert read_schedule(str(path)) == good
    doc = json.loads(path.read_text())
    cases = {
        'overlapping ranges': ({'start': 2}, 'must be non-empty and start at or after'),
        'a repeated name': ({'name': 'one'}, 'is empty or repeated'),
        'a string index': ({'stop': '5'}, 'stop must be int'),
        'a missing key': (None, 'expected exactly the keys'),
    }
    for what, (change, words) in cases.items():
        phases = [dict(p) for p in doc['phases']]
        if change is None:
            del phases[1]['seed']
        else:
            phases[1].update(change)
        path.write_text(json.dumps({'phases': phases}))
        with pytest.raises(StartupError) as exc:
            read_schedule(str(path))
        assert str(path) in str(exc.value) and words in str(exc.value), what
    path.write_text('{"phases": []}')
    with pytest.raises(StartupError, match='non-empty list'):
        read_schedule(str(path))


def test_several_scenario_files_follow_one_another(tmp_path):
    import os

    from artplan_ros.core.scenarios import load_scenario_files, load_scenarios, ScenarioError

    training = REPO / 'config' / 'scenarios' / 'training.yaml'
    both = load_scenario_files(f'{SMOKE}{os.pathsep}{training}{os.pathsep}{SMOKE}')
    alone = load_scenarios(SMOKE) + load_scenarios(training) + load_scenarios(SMOKE)
    assert both == alone                     # names repeat across files, not within one
    with pytest.raises(ScenarioError, match='missing.yaml'):
        load_scenario_files(f'{SMOKE}{os.pathsep}{tmp_path / "missing.yaml"}')


@pytest.mark.ros
@pytest.mark.slow
def test_one_graph_runs_every_phase_like_the_inprocess_engine(ros_env, tmp_path):
    """The experiment on one graph start: the in-process engine's episodes and knowledge."""
    from artplan_ros.core.persistence import first_difference
    from artplan_ros.experiment import GraphEngine, InprocessEngine, run_experiment

    tests = [('random', REPO / 'config' / 'scenarios' / 'random.yaml'), ('smoke', SMOKE)]
    graph = run_experiment(GraphEngine(env=ros_env), seed=5, out_dir=tmp_path / 'g',
                           tests=tests, bag_dir=tmp_path / 'bags')
    ref = run_experiment(InprocessEngine(), seed=5, out_dir=tmp_path / 'i', tests=tests)
    a = [e.to_dict() for e in graph.episodes]
    b = [e.to_dict() for e in ref.episodes]
    assert [(e['phase'], e['test_set']) for e in a] == [(e['phase'], e['test_set']) for e in b]
    assert len(a) == 134 + 134 + 20 + 4
    for x, y in zip(a, b):                   # field by field: every field both engines write
        assert set(x) == set(y), (x['phase'], x['index'])
        diff = {k: (x[k], y[k]) for k in x if x[k] != y[k]}
        assert not diff, (x['phase'], x['test_set'], x['index'], diff)
    # the graph started once: one bringup, one bag holding every phase
    logs = tmp_path / 'g' / 'graph' / 'experiment' / 'logs'
    assert (logs / 'bringup.log').read_text().count('[bringup] starting') == 1
    assert sorted(p.name for p in (tmp_path / 'bags').iterdir()) == ['experiment']
    # the same episodes with most of them run on their preview (docs/architecture.md, the
    # boundary between two episodes): the planner's last line counts them (> 0 of 292, not
    # a share: a preview late on a loaded machine starts its episode the other way)
    import re
    counts = re.findall(r'(\d+) episodes started on their preview',
                        (logs / 'planner.log').read_text())
    assert counts and int(counts[-1]) > 0, counts
    # every episode started and ended, the last one of every phase too (its END comes from its
    # result, whose index is the one within its phase)
    assert _episode_events(tmp_path / 'bags' / 'experiment') == [
        (kind, i) for i in range(len(a)) for kind in ('START', 'END')]
    for name in ('organized', 'random', 'experienced', 'experienced-smoke'):
        g = load_state(tmp_path / 'g' / 'knowledge' / f'{name}.json')
        i = load_state(tmp_path / 'i' / 'knowledge' / f'{name}.json')
        g.pop('runs', None)                  # the graph's ledger of committed episodes
        assert first_difference(i, g) is None, name


def _episode_events(bag: Path) -> list[tuple[str, int]]:
    """Return the bag's episode events as (START or END, the world's episode index)."""
    from artplan_ros.nodes.recorder import make_typestore
    from rosbags.rosbag2 import Reader

    store = make_typestore()
    out = []
    with Reader(bag) as reader:
        conns = [c for c in reader.connections if c.topic.endswith('/episode_event')]
        assert conns, [c.topic for c in reader.connections]
        for conn, _t, raw in reader.messages(connections=conns):
            msg = store.deserialize_cdr(raw, conn.msgtype)
            kind = {msg.START: 'START', msg.END: 'END'}.get(msg.event, msg.event)
            out.append((kind, int(msg.episode)))
    return out


def test_a_phase_file_another_run_holds_is_refused_before_anything_starts(tmp_path, ros_env):
    from artplan_ros.core.persistence import KnowledgeInUse, KnowledgeLock
    from artplan_ros.graph import GraphPhase, run_graph_phases

    held = tmp_path / 'held.json'
    held.write_text('the other run keeps this')
    holder = KnowledgeLock(held).acquire()
    try:
        with pytest.raises(KnowledgeInUse, match='in use by'):
            run_graph_phases([GraphPhase('one', 'run', SMOKE, 1, knowledge=held)],
                             out_dir=tmp_path / 'out', env=ros_env, timeout=60)
    finally:
        holder.release()
    assert held.read_text() == 'the other run keeps this'
    assert not (tmp_path / 'out' / 'logs').exists()          # no graph was started
