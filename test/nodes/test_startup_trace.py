# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The start-up trace (ARTPLAN_STARTUP_TRACE) and the per-code-version answer cache."""

from __future__ import annotations

import os
import subprocess
import sys
import time

from artplan_ros import code_cache


def test_trace_lines_start_with_the_process_start_and_need_the_variable(tmp_path):
    trace = tmp_path / 'trace.txt'
    code = ('from artplan_ros.nodes.startup_trace import mark\n'
            "mark('one')\nmark('two', who='someone')\n")
    env = dict(os.environ)
    env.pop('ARTPLAN_STARTUP_TRACE', None)
    t0 = time.time()
    subprocess.run([sys.executable, '-c', code], env=env, check=True)
    assert not trace.exists()                       # nothing without the variable
    env['ARTPLAN_STARTUP_TRACE'] = str(trace)
    subprocess.run([sys.executable, '-c', code], env=env, check=True)
    rows = [line.split() for line in trace.read_text().splitlines()]
    assert [(r[2], r[3]) for r in rows] == [('-c', 'process-start'), ('-c', 'one'),
                                            ('someone', 'two')]
    assert len({r[1] for r in rows}) == 1 and rows[0][1] != str(os.getpid())   # the child's
    times = [float(r[0]) for r in rows]
    assert t0 - 1.0 < times[0] <= times[1] <= times[2] <= time.time()


def test_cached_answers_are_kept_per_code_version(tmp_path, monkeypatch):
    calls = []

    def compute():
        calls.append(1)
        return {'answer': len(calls)}

    monkeypatch.setattr(code_cache, '_KEY', ['test-version-1'])
    name = f'test-answer-{os.getpid()}'
    try:
        assert code_cache.cached(name, compute) == {'answer': 1}
        assert code_cache.cached(name, compute) == {'answer': 1} and len(calls) == 1
        monkeypatch.setattr(code_cache, '_KEY', ['test-version-2'])   # the code changed
        assert code_cache.cached(name, compute) == {'answer': 2} and len(calls) == 2
        folder = code_cache.Path(code_cache.__file__).parent / '__pycache__'
        assert [p.name for p in folder.glob(f'{name}-*.json')] == [f'{name}-test-version-2.json']
    finally:
        for p in (code_cache.Path(code_cache.__file__).parent / '__pycache__').glob(f'{name}-*'):
            p.unlink()


def test_the_code_key_changes_with_a_module(tmp_path):
    pkg = tmp_path / 'pkg'
    (pkg / 'sub').mkdir(parents=True)
    (pkg / 'a.py').write_text('x = 1\n')
    (pkg / 'sub' / 'b.py').write_text('y = 2\n')
    (pkg / 'notes.txt').write_text('not code')
    first = code_cache.key_of(pkg)
    assert first and code_cache.key_of(pkg) == first          # the same code, the same key
    (pkg / 'notes.txt').write_text('other text')
    assert code_cache.key_of(pkg) == first                    # only modules count
    (pkg / 'sub' / 'b.py').write_text('y = 22\n')
    second = code_cache.key_of(pkg)
    assert second != first
    (pkg / 'c.py').write_text('')
    assert code_cache.key_of(pkg) not in (first, second)      # a new module
    assert code_cache.code_key() == code_cache.code_key()     # once per process


def test_the_recorders_kept_message_definitions_are_the_typestores():
    from artplan_ros.nodes.common import TOPICS
    from artplan_ros.nodes.recorder import make_typestore, message_definitions

    kept = message_definitions()
    store = make_typestore()
    assert set(kept) == {t.type for t in TOPICS}
    for msgtype, (msgdef, rihs01) in kept.items():
        assert msgdef == store.generate_msgdef(msgtype, ros_version=2)[0]
        assert rihs01 == store.hash_rihs01(msgtype) and rihs01.startswith('RIHS01_')
    assert message_definitions() == kept                    # read back from the cache
