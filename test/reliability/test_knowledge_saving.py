# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Knowledge is never lost silently: a failed save fails the run, the fallback keeps it; one writer.

Real `artplan run` processes (the graph engine: real nodes over Fast DDS), a real
full tmpfs and a real read-only bind mount (CI runs as root, so file modes alone
would block nothing); skipped with the reason where mounting is not permitted.
"""

from __future__ import annotations

from contextlib import contextmanager
import os
from pathlib import Path
import subprocess
import sys

from artplan_ros.core.persistence import KnowledgeLock, load_state
import pytest
from rel_helpers import NodeProc, piped, REPO

SMOKE = REPO / 'config' / 'scenarios' / 'smoke.yaml'
SMOKE_EPISODES = 4


def artplan(
    *args: str, env: dict | None = None, timeout: float = 300
) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, '-m', 'artplan_ros', *args],
        env=env,
        cwd=REPO,
        text=True,
        capture_output=True,
        timeout=timeout,
        stdin=subprocess.DEVNULL,
    )


def _mount(*args: str) -> str | None:
    """Run mount; None when it worked, else why not (for the skip)."""
    try:
        res = subprocess.run(['mount', *args], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f'mount is not available: {exc}'
    return (
        None
        if res.returncode == 0
        else f"mount {' '.join(args)} is not permitted: {res.stderr.strip()}"
    )


@contextmanager
def mounted(*args: str, target: Path):
    why = _mount(*args, str(target))
    if why:
        pytest.skip(why)
    try:
        yield target
    finally:
        subprocess.run(['umount', '-l', str(target)], capture_output=True, timeout=30)


def _trained_knowledge(path: Path) -> int:
    """Return a knowledge file from an in-process run of the smoke set; its episode count."""
    res = artplan(
        'run',
        '--scenarios',
        str(SMOKE),
        '--engine',
        'inprocess',
        '--knowledge',
        str(path),
        '--out',
        str(path.parent.parent / f'seed-{path.parent.name}'),
    )
    assert res.returncode == 0, res.stderr
    return load_state(path)['episodes']


def _fill(directory: Path) -> None:
    """Write a filler file until the file system is full (ENOSPC), then check nothing more fits."""
    fd = os.open(directory / 'filler', os.O_WRONLY | os.O_CREAT, 0o644)
    try:
        with pytest.raises(OSError):
            while True:
                os.write(fd, b'\0' * 512)
    finally:
        os.close(fd)
    fd = os.open(directory / 'probe', os.O_WRONLY | os.O_CREAT, 0o644)
    try:
        with pytest.raises(OSError):
            os.write(fd, b'\0' * 8192)
    finally:
        os.close(fd)
        os.unlink(directory / 'probe')


def _assert_not_saved(
    res, know: Path, out: Path, before: bytes, episodes_before: int, error: str
) -> None:
    assert res.returncode == 1, (res.returncode, res.stdout[-1500:], res.stderr[-3000:])
    fallback = out.resolve() / 'knowledge.unsaved.json'
    line = (
        f'artplan run: error: knowledge not saved: {know.resolve()}: {error}; kept in {fallback}'
    )
    assert line in res.stderr.splitlines(), res.stderr[-3000:]
    assert 'wrote:' not in res.stdout
    assert know.read_bytes() == before                         # the old file is intact
    assert load_state(fallback)['episodes'] == episodes_before + \
        SMOKE_EPISODES   # the run's knowledge


@pytest.mark.ros
@pytest.mark.slow
def test_full_disk_fails_the_run_and_the_fallback_holds_the_knowledge(tmp_path, ros_env):
    disk = tmp_path / 'disk'
    disk.mkdir()
    with mounted('-t', 'tmpfs', '-o', 'size=256k', 'tmpfs', target=disk):
        know = disk / 'robot.knowledge.json'
        before_n = _trained_knowledge(know)
        before = know.read_bytes()
        _fill(disk)
        out = tmp_path / 'out'
        res = artplan(
            'run',
            '--scenarios',
            str(SMOKE),
            '--engine',
            'graph',
            '--knowledge',
            str(know),
            '--out',
            str(out),
            env=ros_env,
        )
        _assert_not_saved(res, know, out, before, before_n, 'No space left on device')


@pytest.mark.parametrize('engine', ['graph', 'inprocess'])
def test_read_only_mount_fails_the_run_and_the_fallback_holds_the_knowledge(
    engine, tmp_path, ros_env
):
    src, ro = tmp_path / 'src', tmp_path / 'ro'
    src.mkdir()
    ro.mkdir()
    know_src = src / 'robot.knowledge.json'
    before_n = _trained_knowledge(know_src)
    with mounted('--bind', str(src), target=ro):
        why = _mount('-o', 'remount,bind,ro', str(ro))
        if why:
            pytest.skip(why)
        know = ro / know_src.name
        before = know.read_bytes()
        out = tmp_path / 'out'
        res = artplan(
            'run',
            '--scenarios',
            str(SMOKE),
            '--engine',
            engine,
            '--knowledge',
            str(know),
            '--out',
            str(out),
            env=ros_env,
        )
        _assert_not_saved(res, know, out, before, before_n, 'Read-only file system')


@pytest.mark.ros
@pytest.mark.slow
def test_a_knowledge_file_in_use_is_refused_naming_the_other_process(tmp_path, ros_env):
    know = tmp_path / 'robot.knowledge.json'
    with KnowledgeLock(know):                    # this test process is "the other run"
        res = artplan(
            'run',
            '--scenarios',
            str(SMOKE),
            '--engine',
            'graph',
            '--knowledge',
            str(know),
            '--out',
            str(tmp_path / 'out'),
            env=ros_env,
        )
        assert res.returncode == 1, (res.stdout[-1000:], res.stderr[-2000:])
        assert (
            f'artplan run: error: {know}: the knowledge file is in use by process {os.getpid()}'
            in res.stderr
        ), res.stderr
        assert not (tmp_path / 'out' / 'logs').exists()        # refused before any node started
        # a recognizer started on its own (a race past the CLI's check) refuses too, naming the
        # holder
        node = NodeProc('recognizer', tmp_path, {'knowledge_file': str(know)}, env=ros_env)
        assert node.wait_exit(120) == 2, node.text()[-2000:]
        assert f'is in use by process {os.getpid()}' in node.text(), node.text()[-2000:]
    assert not know.exists()


@pytest.mark.ros
@pytest.mark.slow
def test_two_runs_started_at_once_on_one_knowledge_file_never_lose_episodes(tmp_path, ros_env):
    """Check one run gets the file, the other is refused naming it (or resumes a finished one)."""
    know = tmp_path / 'shared.knowledge.json'
    procs = [
        piped('artplan_ros', 'run', '--scenarios', str(SMOKE), '--engine', 'graph', '--knowledge',
              str(know), '--out', str(tmp_path / f'out{i}'), env=ros_env)
        for i in range(2)
    ]
    outs = [p.communicate(timeout=300) for p in procs]
    codes = [p.returncode for p in procs]
    assert 0 in codes, outs
    for code, (_, err) in zip(codes, outs):
        if code != 0:
            assert (
                code == 1
                and 'artplan run: error: ' in err
                and 'the knowledge file is in use by process' in err
            ), err
            assert len(err.strip().splitlines()[-1]) > 0 and 'Traceback' not in err
    assert load_state(know)['episodes'] == SMOKE_EPISODES * codes.count(0)   # no last-writer-wins


def test_a_fallback_that_cannot_be_written_either_is_said_so(tmp_path):
    """Check that with the file and the fallback on a read-only mount the reason names both."""
    from artplan_ros.core.persistence import save_with_fallback
    from knowledge_helpers import trained_experience

    src, ro = tmp_path / 'src', tmp_path / 'ro'
    src.mkdir()
    ro.mkdir()
    with mounted('--bind', str(src), target=ro):
        why = _mount('-o', 'remount,bind,ro', str(ro))
        if why:
            pytest.skip(why)
        know, fallback = ro / 'k.json', ro / 'knowledge.unsaved.json'
        text = save_with_fallback(know, trained_experience(episodes=2), fallback)
    assert text == (f'{know}: Read-only file system; the fallback {fallback} could not be written '
                    'either: Read-only file system'), text


def test_a_run_counts_the_episodes_its_recognizer_loaded_not_those_before_its_start(tmp_path):
    """Two runs at once on one file: the one let in after the other's end loads its episodes."""
    from artplan_ros.graph import _episodes_loaded

    know = tmp_path / 'k.json'
    logs = tmp_path / 'logs'
    assert _episodes_loaded(logs, know, 7) == 7            # no log: the count before the start
    logs.mkdir()
    line = '[INFO] [1.0] [recognizer]: {} {}: {} classes, 2 plans, {} episodes\n'
    (logs / 'recognizer.log').write_text(
        line.format('loaded knowledge from', '/elsewhere.json', 1, 9)
        + line.format('loaded knowledge from', know.resolve(), 3, 4)
        + line.format('loaded knowledge from', know.resolve(), 3, 6))    # a respawn's
    assert _episodes_loaded(logs, know, 0) == 4
    assert _episodes_loaded(logs, tmp_path / 'other.json', 5) == 5
    (logs / 'recognizer.log').write_text(
        f'no knowledge in {know.resolve()} yet: 0 classes, 0 plans, 0 episodes\n'
        + line.format('loaded knowledge from', know.resolve(), 3, 6))    # a respawn's
    assert _episodes_loaded(logs, know, 7) == 0


def test_a_file_another_run_added_to_after_this_one_counts_as_saved_by_its_ledger(tmp_path):
    """Two runs at once: the first is checked after the second, let in, added its episodes."""
    from artplan_ros.core.persistence import KnowledgeNotSaved, save_knowledge
    from artplan_ros.graph import _check_saved
    from knowledge_helpers import trained_experience

    exp = trained_experience(episodes=8)
    for run_id, episodes in (('run_a', range(4)), ('run_b', range(4))):
        for e in episodes:                   # each run's commits, as the recognizer records them
            exp.ledger.record(run_id, '', 'run', e, e, '', '', True, 1.0, 1)
    know = tmp_path / 'k.json'
    save_knowledge(know, exp)
    logs = tmp_path / 'logs'
    args = (know, 4, tmp_path / 'fallback.json', logs)
    _check_saved(*args, run=('run_a', 4))    # 8 in the file: run_a's 4 are among them
    for run in (None, ('run_c', 4), ('run_a', 5)):
        with pytest.raises(KnowledgeNotSaved, match='it holds 8 episodes, the run committed 4'):
            _check_saved(*args, run=run)
    _check_saved(know, 8, tmp_path / 'fallback.json', logs)
