# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The artplan CLI: engines agree on `run`, `cluster` is stable, bad input exits 2 in one line."""

from __future__ import annotations

import json
import os
from pathlib import Path
import subprocess
import sys

from artplan_ros.cli import load_grids, main
import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
SMOKE = REPO / 'config' / 'scenarios' / 'smoke.yaml'
TRAINING = REPO / 'config' / 'scenarios' / 'training.yaml'


def artplan(args, env=None, timeout=300):
    """Run the real command (`python -m artplan_ros`) as a user would."""
    return subprocess.run([sys.executable, '-m', 'artplan_ros', *map(str, args)], cwd=REPO,
                          env=env, capture_output=True, text=True, timeout=timeout)


# ---------------------------------------------------------------------------
# run: graph and in-process give the same episodes


@pytest.mark.ros
@pytest.mark.slow
def test_run_gives_the_same_episodes_with_both_engines(ros_env, tmp_path):
    runs = {}
    for engine in ('inprocess', 'graph'):
        out = tmp_path / engine
        proc = artplan(['run', '--scenarios', SMOKE, '--engine', engine, '--seed', '11',
                        '--out', out], env=ros_env)
        assert proc.returncode == 0, proc.stderr[-3000:]
        assert 'Traceback' not in proc.stderr
        assert str(out / 'results.json') in proc.stdout
        runs[engine] = json.loads((out / 'results.json').read_text())
    a, b = runs['inprocess']['episodes'], runs['graph']['episodes']
    assert len(a) == 4 and [e['phase'] for e in a] == ['run'] * 4
    assert a == b
    assert runs['inprocess']['summary']['phases'] == runs['graph']['summary']['phases']


def test_run_inprocess_writes_results_and_knowledge(tmp_path, capsys):
    out, kn = tmp_path / 'out', tmp_path / 'robot.json'
    assert main(['run', '--scenarios', str(SMOKE), '--engine', 'inprocess', '--seed', '5',
                 '--out', str(out), '--knowledge', str(kn)]) == 0
    doc = json.loads((out / 'results.json').read_text())
    assert [e['scenario'] for e in doc['episodes']] == ['smoke_open', 'smoke_wall', 'smoke_cup',
                                                        'smoke_gap']
    assert [e['index'] for e in doc['episodes']] == [0, 1, 2, 3]
    assert doc['summary']['phases']['run']['episodes'] == 4
    assert kn.is_file()
    printed = capsys.readouterr().out
    assert str(out / 'results.json') in printed and str(kn) in printed
    # a second run resumes from the knowledge file: the classes it knew are not new again
    first_classes = doc['episodes'][-1]['n_classes']
    out2 = tmp_path / 'out2'
    assert main(['run', '--scenarios', str(SMOKE), '--engine', 'inprocess', '--seed', '5',
                 '--out', str(out2), '--knowledge', str(kn)]) == 0
    doc2 = json.loads((out2 / 'results.json').read_text())
    assert doc2['summary']['phases']['run']['classes_at_start'] == first_classes
    assert doc2['episodes'][0]['n_classes'] >= first_classes


def test_run_is_deterministic_for_a_seed(tmp_path):
    docs = []
    for i in range(2):
        out = tmp_path / f'o{i}'
        assert main(['run', '--scenarios', str(SMOKE), '--engine', 'inprocess', '--seed', '2',
                     '--out', str(out)]) == 0
        docs.append(json.loads((out / 'results.json').read_text())['episodes'])
    assert docs[0] == docs[1]


# ---------------------------------------------------------------------------
# cluster


def _grids(n: int = 30, seed: int = 4) -> np.ndarray:
    """Seeded 12x12 structures: a bar of random position and length, some noise."""
    rng = np.random.default_rng(seed)
    g = np.zeros((n, 12, 12), dtype=np.uint8)
    for p in range(n):
        r, c, w = rng.integers(2, 9), rng.integers(0, 6), rng.integers(3, 7)
        if p % 2:
            g[p, r, c:c + w] = 1
        else:
            g[p, r - 2:r + 2, c] = 1
        g[p][rng.random((12, 12)) < 0.03] = 1
    return g


@pytest.mark.parametrize('mode,flags', [
    ('shadowed', ['--rho', '0.6', '--beta', '0.3', '--cmax', '3']),
    ('fuzzy', ['--rho', '0.7', '--beta', '1.0', '--alpha', '0.001']),
    ('art1', ['--rho', '0.5']),
])
def test_cluster_labels_are_stable_and_equal_the_library(tmp_path, capsys, mode, flags):
    from artplan_ros.cli import cluster_labels

    path = tmp_path / 'g.npz'
    grids = _grids()
    np.savez(path, grids=grids)
    outs = []
    for _ in range(3):
        assert main(['cluster', str(path), '--mode', mode, *flags, '--json']) == 0
        outs.append(json.loads(capsys.readouterr().out))
    assert outs[0] == outs[1] == outs[2]
    labels = outs[0]['labels']
    assert len(labels) == len(grids) and all(isinstance(v, int) for v in labels)
    assert outs[0]['n_classes'] == len(set(labels)) >= 1
    kw = dict(zip([f[2:] for f in flags[::2]], map(float, flags[1::2])))
    if 'cmax' in kw:
        kw['cmax'] = int(kw['cmax'])
    assert labels == cluster_labels(grids, mode, **kw)
    # the library itself, called directly on the same (prepared) data, gives the same labels
    from artplan_ros.core import art
    if 'cmax' in kw:
        kw['c_max'] = kw.pop('cmax')
    if mode == 'shadowed':
        # the command's defaults are the robot's recognizer (what the experiment uses)
        direct = art.ShadowedART(**{**art.RECOGNIZER_DEFAULTS, **kw}).fit(grids.copy())
    elif mode == 'fuzzy':
        direct = art.FuzzyART(**kw).fit(art.FuzzyART.prepare_data(grids.copy()))
    else:
        direct = art.ART1(**kw).fit(grids.copy())
    assert labels == [int(v) for v in direct]
    assert len(set(labels)) > 1          # the input is not degenerate: several classes form


def test_cluster_text_output(tmp_path, capsys):
    path = tmp_path / 'g.npz'
    np.savez(path, grids=_grids(8))
    assert main(['cluster', str(path), '--mode', 'art1']) == 0
    out = capsys.readouterr().out
    assert '8 grids' in out and 'labels:' in out


def test_cluster_accepts_bool_and_float_grids(tmp_path):
    g = _grids(5)
    for arr in (g.astype(bool), g.astype(float)):
        np.savez(tmp_path / 'g.npz', grids=arr)
        assert np.array_equal(load_grids(tmp_path / 'g.npz'), g)


# ---------------------------------------------------------------------------
# malformed input: status 2, one line naming the file and the problem


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def _bad_inputs(tmp: Path) -> dict:
    """Name -> (argv, text that must appear in the message)."""
    good = SMOKE.read_text()
    g = _grids(4)
    np.savez(tmp / 'nokey.npz', maps=g)
    np.savez(tmp / 'dtype.npz', grids=np.array([['a', 'b'], ['c', 'd']]))
    np.savez(tmp / 'shape2d.npz', grids=g[0])
    np.savez(tmp / 'values.npz', grids=g * 2)
    np.savez(tmp / 'empty.npz', grids=np.zeros((0, 5, 5), dtype=np.uint8))
    np.save(tmp / 'single.npy', g)
    (tmp / 'outfile').write_text('x')
    (tmp / 'bad.knowledge').write_text('{"format": "artplan-knowledge", "version": 1')
    yaml_bad = _write(tmp / 'bad.yaml', 'scenarios: [name: x\n  map: |\n')
    ragged = _write(tmp / 'ragged.yaml', 'scenarios:\n- name: r\n  map: |\n    ..G..\n    ...\n'
                    '    ..S..\n    .....\n    .....\n')
    two_s = _write(tmp / 'twos.yaml', good.replace('.....G.', 'S....G.', 1))
    chars = _write(tmp / 'chars.yaml', good.replace('.....G.', '..x..G.', 1))
    empty = _write(tmp / 'empty.yaml', 'scenarios: []\n')
    nolist = _write(tmp / 'nolist.yaml', 'maps: 3\n')
    no_map = _write(tmp / 'nomap.yaml', 'scenarios:\n- name: m\n  map_file: gone/office.yaml\n'
                    '  start: [0.5, 0.5]\n  goal: [2.5, 0.5]\n')
    binary = tmp / 'binary.yaml'
    binary.write_bytes(b'\xff\xfe\x00garbage\x81')
    run = ['run', '--engine', 'inprocess', '--out', str(tmp / 'o'), '--scenarios']
    exp = ['experiment', '--engine', 'inprocess', '--out', str(tmp / 'o')]
    return {
        '--seed with --seeds': (exp + ['--seed', '1', '--seeds', '0-2'], 'not allowed with'),
        'empty seed range': (exp + ['--seeds', '4-2'], '4-2'),
        'seed list not numbers': (exp + ['--seeds', '0,x'], "'x'"),
        'repeated seed': (exp + ['--seeds', '1,2,1'], 'repeated'),
        'seed range out of range': (exp + ['--seeds', '0-9999999999'], 'seed'),
        'negative random sets': (exp + ['--random-sets', '-1'], '--random-sets'),
        'missing test file': (exp + ['--test', str(tmp / 'nope-test.yaml')], 'nope-test.yaml'),
        'malformed test file': (exp + ['--test', str(ragged)], 'ragged'),
        'missing scenario file': (run + [str(tmp / 'nope.yaml')], 'nope.yaml'),
        'scenario path is a directory': (run + [str(tmp)], str(tmp)),
        'bad YAML': (run + [str(yaml_bad)], 'bad.yaml'),
        'ragged rows': (run + [str(ragged)], 'ragged'),
        'two starts': (run + [str(two_s)], 'twos.yaml'),
        'unknown character': (run + [str(chars)], 'chars.yaml'),
        'empty scenario list': (run + [str(empty)], 'empty.yaml'),
        'no scenarios key': (run + [str(nolist)], 'nolist.yaml'),
        'not UTF-8': (run + [str(binary)], 'binary.yaml'),
        'corrupt knowledge file': (
            run + [str(SMOKE), '--knowledge', str(tmp / 'bad.knowledge')],
            'bad.knowledge',
        ),
        '--out is a file': (
            [
                'run',
                '--engine',
                'inprocess',
                '--scenarios',
                str(SMOKE),
                '--out',
                str(tmp / 'outfile'),
            ],
            'outfile',
        ),
        '--bag without graph': (run + [str(SMOKE), '--bag'], '--bag'),
        '--live without graph': (run + [str(SMOKE), '--live'], '--live'),
        'bad live port': (run + [str(SMOKE), '--live-port', '70000'], 'port must be 1..65535'),
        'missing map file': (run + [str(no_map)], 'office.yaml: no such map file'),
        'bad seed': (run + [str(SMOKE), '--seed', '-4'], 'seed'),
        'unknown engine': (run + [str(SMOKE), '--engine', 'warp'], 'warp'),
        'missing npz': (['cluster', str(tmp / 'none.npz'), '--mode', 'fuzzy'], 'none.npz'),
        'npz not a zip': (['cluster', str(SMOKE), '--mode', 'fuzzy'], 'smoke.yaml'),
        'npy not npz': (['cluster', str(tmp / 'single.npy'), '--mode', 'fuzzy'], 'single.npy'),
        'bad npz key': (['cluster', str(tmp / 'nokey.npz'), '--mode', 'fuzzy'], 'grids'),
        'wrong dtype': (['cluster', str(tmp / 'dtype.npz'), '--mode', 'fuzzy'], 'dtype'),
        'wrong shape': (['cluster', str(tmp / 'shape2d.npz'), '--mode', 'art1'], 'shape'),
        'values not 0/1': (['cluster', str(tmp / 'values.npz'), '--mode', 'shadowed'], '0 and 1'),
        'zero grids': (['cluster', str(tmp / 'empty.npz'), '--mode', 'shadowed'], 'shape'),
        'rho out of range': (
            ['cluster', str(tmp / 'nokey.npz'), '--mode', 'fuzzy', '--rho', '1.5'],
            'rho',
        ),
        'flag the mode does not use': (
            ['cluster', str(tmp / 'nokey.npz'), '--mode', 'art1', '--cmax', '3'],
            '--cmax',
        ),
        'unknown mode': (['cluster', str(tmp / 'nokey.npz'), '--mode', 'kmeans'], 'kmeans'),
    }


CASES = [
    '--seed with --seeds', 'empty seed range', 'seed list not numbers', 'repeated seed',
    'seed range out of range', 'negative random sets', 'missing test file', 'malformed test file',
    'missing scenario file', 'scenario path is a directory', 'bad YAML', 'ragged rows',
    'two starts', 'unknown character', 'empty scenario list', 'no scenarios key', 'not UTF-8',
    'corrupt knowledge file', '--out is a file', '--bag without graph', '--live without graph',
    'bad live port', 'missing map file', 'bad seed',
    'unknown engine', 'missing npz', 'npz not a zip', 'npy not npz', 'bad npz key', 'wrong dtype',
    'wrong shape', 'values not 0/1', 'zero grids', 'rho out of range',
    'flag the mode does not use', 'unknown mode']


@pytest.mark.parametrize('case', CASES)
def test_malformed_input_exits_2_with_one_line(tmp_path, capsys, case):
    argv, needle = _bad_inputs(tmp_path)[case]
    rc = main(argv)
    captured = capsys.readouterr()
    assert rc == 2, (case, captured.err)
    err = captured.err.strip()
    assert err and '\n' not in err, err
    assert 'Traceback' not in err
    assert needle in err, (needle, err)
    assert captured.out == ''
    assert not (tmp_path / 'o' / 'results.json').exists()
    if argv[0] == 'experiment':
        assert not (tmp_path / 'o').exists()            # refused before any output


def test_malformed_input_from_the_real_command_has_no_traceback(tmp_path):
    bad = _write(tmp_path / 'bad.yaml', 'scenarios:\n- name: a\n  map: |\n    ..G\n    ...\n')
    for argv in (['run', '--scenarios', bad, '--engine', 'inprocess', '--out', tmp_path / 'o'],
                 ['cluster', tmp_path / 'missing.npz', '--mode', 'shadowed', '--json'],
                 ['experiment', '--engine', 'nope']):
        proc = artplan(argv, env=dict(os.environ))
        assert proc.returncode == 2, proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and 'Traceback' not in proc.stderr, proc.stderr
        assert proc.stdout == ''


@pytest.mark.parametrize('text, seeds', [('0-4', [0, 1, 2, 3, 4]), ('3', [3]), ('7-7', [7]),
                                         ('5,1,9', [5, 1, 9]), (' 2 - 3 ', [2, 3])])
def test_seeds_take_a_range_or_a_list(text, seeds):
    from artplan_ros.cli import build_parser
    args = build_parser().parse_args(['experiment', '--seeds', text])
    assert args.seeds == seeds
    assert build_parser().parse_args(
        ['experiment']).seeds is None        # --seed stays the default
    assert build_parser().parse_args(['experiment']).seed == 0


def test_help_and_no_command():
    assert main(['--help']) == 0
    assert main([]) == 2
