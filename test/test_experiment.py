# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
`artplan experiment --engine inprocess` on the embedded default: files, figures, report.

The report's numbers are parsed back and compared with results.json, and the
summary in results.json with what the episode list itself says.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
import re
import statistics

from artplan_ros.cli import main
from artplan_ros.core.persistence import load_knowledge
from artplan_ros.report import parse_report_table, ROW_LABELS
from artplan_ros.results import summarize
import numpy as np
from PIL import Image
import pytest
from sklearn.metrics import adjusted_rand_score
import yaml

REPO = Path(__file__).resolve().parents[1]
FIGS = ('fig6_organized.png', 'fig7_random.png', 'fig8_experienced.png')


@pytest.fixture(scope='module')
def experiment(tmp_path_factory):
    out = tmp_path_factory.mktemp('experiment') / 'out'
    rc = main(['experiment', '--engine', 'inprocess', '--seed', '3', '--out', str(out)])
    assert rc == 0
    return out, json.loads((out / 'results.json').read_text())


def _names(path: Path) -> list[str]:
    return [s['name'] for s in yaml.safe_load(path.read_text())['scenarios']]


def test_writes_every_file(experiment):
    out, _ = experiment
    for name in ('results.json', 'knowledge.csv', 'report.md', *FIGS):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name


def test_phases_follow_the_protocol(experiment):
    _, doc = experiment
    eps = doc['episodes']
    training = _names(REPO / 'config/scenarios/training.yaml')
    random_set = _names(REPO / 'config/scenarios/random.yaml')
    by = {p: [e for e in eps if e['phase'] == p]
          for p in ('train-organized', 'train-random', 'test')}
    assert [e['phase'] for e in eps] == (['train-organized'] * len(training)
                                         + ['train-random'] * len(training)
                                         + ['test'] * len(random_set))
    assert [e['scenario'] for e in by['train-organized']] == training       # file order
    shuffled = [e['scenario'] for e in by['train-random']]
    assert sorted(shuffled) == sorted(training) and shuffled != training    # a real permutation
    assert [e['scenario'] for e in by['test']] == random_set
    for phase, sel in by.items():
        assert [e['index'] for e in sel] == list(range(len(sel))), phase
    # both trainings start from the network CCS initiated with the training structures
    # (no plans yet); the test robot is the random-order one
    out, _ = experiment
    initiated = load_knowledge(out / 'knowledge' / 'initiated.json')
    n0 = initiated.n_classes
    assert 1 <= n0 <= len(training) // 4 and len(initiated.library) == 0
    for phase in ('train-organized', 'train-random'):
        first = by[phase][0]
        assert first['n_classes'] == n0 + int(first['new_class']) and not first['used_plan'], phase
    first = by['test'][0]
    assert first['n_classes'] == by['train-random'][-1]['n_classes'] + int(first['new_class'])
    assert (
        doc['summary']['phases']['test']['classes_at_start'] == by['train-random'][-1]['n_classes']
    )
    for e in eps:
        for key in ('index', 'phase', 'scenario', 'paradigm', 'class_id', 'new_class', 'used_plan',
                    'reached_goal', 'path_length', 'moves', 'collisions', 'total_reward',
                    'knowledge_level', 'n_classes', 'seed', 'test_set'):
            assert key in e, key
        assert e['seed'] == 3
        assert e['test_set'] == ('random' if e['phase'] == 'test' else None)


def test_test_phase_starts_from_the_random_order_knowledge(experiment, tmp_path):
    """Check replaying the test phase from knowledge/random.json gives its episodes."""
    from artplan_ros.experiment import InprocessEngine, read_scenarios
    out, doc = experiment
    test = [e for e in doc['episodes'] if e['phase'] == 'test']
    scen = read_scenarios(REPO / 'config/scenarios/random.yaml')
    replay = {}
    for name in ('random', 'organized'):
        eps = InprocessEngine().run_phase(scen, REPO / 'config/scenarios/random.yaml', seed=3,
                                          phase='test', out_dir=tmp_path,
                                          knowledge_in=out / 'knowledge' / f'{name}.json')
        replay[name] = [{k: v for k, v in e.to_dict().items() if k not in ('seed', 'test_set')}
                        for e in eps]
    mine = [{k: v for k, v in e.items() if k not in ('seed', 'test_set')} for e in test]
    assert replay['random'] == mine
    assert replay['organized'] != mine


def test_summary_is_what_the_episodes_say(experiment):
    _, doc = experiment
    eps, s = doc['episodes'], doc['summary']
    assert s == summarize(eps, **{k: v for k, v in s.items()
                                  if k not in ('episodes', 'phases', 'partition_agreement',
                                               'path_over_shortest', 'test_sets')})
    assert list(s['test_sets']) == ['random'] and s['test_sets']['random'] == s['phases']['test']
    for phase, ps in s['phases'].items():
        sel = [e for e in eps if e['phase'] == phase]
        assert ps['episodes'] == len(sel)
        assert ps['classes'] == sel[-1]['n_classes']
        assert ps['new_classes'] == sum(e['new_class'] for e in sel)
        ks = [e['knowledge_level'] for e in sel]
        assert ps['k_max_sample'] == int(np.argmax(ks)) + 1
        plateau = int(np.flatnonzero(np.array(ks) >= 0.95 * max(ks))[0]) + 1
        assert ps['k_plateau_sample'] == plateau <= ps['k_max_sample']
        assert ps['solved_from_experience'] == sum(
            1 for e in sel if e['used_plan'] and not e['searched'] and e['reached_goal'])
    org = {e['scenario']: e['class_id'] for e in eps if e['phase'] == 'train-organized'}
    rnd = {e['scenario']: e['class_id'] for e in eps if e['phase'] == 'train-random'}
    names = sorted(org)
    ari = adjusted_rand_score([org[n] for n in names], [rnd[n] for n in names])
    assert s['partition_agreement']['adjusted_rand_index'] == pytest.approx(ari, abs=1e-12)


def _num(cell: str, i: int = 0) -> float:
    return float(re.findall(r'-?\d+(?:\.\d+)?', cell)[i])


def test_report_numbers_equal_results_json(experiment):
    out, doc = experiment
    s = doc['summary']
    table = parse_report_table((out / 'report.md').read_text())
    assert set(table) == set(ROW_LABELS)
    org, rnd, test = (s['phases'][p] for p in ('train-organized', 'train-random', 'test'))
    assert _num(table['classes_organized']) == org['classes']
    assert _num(table['classes_random']) == rnd['classes']
    agree = s['partition_agreement']
    assert table['partitions_identical'].startswith('yes' if agree['identical'] else 'no')
    assert _num(table['partitions_identical']) == pytest.approx(agree['adjusted_rand_index'],
                                                                abs=5e-4)
    assert _num(table['k_max_sample_random']) == rnd['k_max_sample']
    assert _num(table['k_max_sample_random'], 1) == pytest.approx(rnd['k_max'], abs=5e-4)
    assert _num(table['k_plateau_sample_random']) == rnd['k_plateau_sample']
    assert _num(table['new_classes_test']) == test['new_classes']
    assert _num(table['solved_from_experience_test']) == test['solved_from_experience']
    assert _num(table['solved_from_experience_test'], 1) == test['episodes'] == 20
    pos = s['path_over_shortest']
    for key, name in (('path_first', 'first_encounter'), ('path_experience', 'with_experience')):
        if pos[name] is None:
            assert table[key].startswith('n/a')
        else:
            assert _num(table[key]) == pytest.approx(pos[name], abs=5e-4)
        assert int(re.search(r'n=(\d+)', table[key]).group(1)) == pos[f'{name}_solved']


def test_knowledge_csv_matches_episodes(experiment):
    out, doc = experiment
    with open(out / 'knowledge.csv', newline='') as f:
        rows = list(csv.DictReader(f))
    eps = doc['episodes']
    assert len(rows) == len(eps)
    for r, e in zip(rows, eps):
        assert (r['phase'], int(r['index']), r['scenario']) == (
            e['phase'], e['index'], e['scenario'])
        assert float(r['knowledge_level']) == e['knowledge_level']
        assert int(r['n_classes']) == e['n_classes']


@pytest.mark.parametrize('name', FIGS)
def test_figures_are_real_pngs(experiment, name):
    out, _ = experiment
    path = out / name
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    with Image.open(path) as im:
        im.load()
        w, h = im.size
        px = np.asarray(im.convert('RGB'), dtype=float)
    assert w >= 400 and h >= 250
    assert px.std() > 10                                   # not a blank canvas
    colours = {tuple(c) for c in px.reshape(-1, 3)[::7].astype(int)}
    assert len(colours) > 20                                # axes, text, two curves
    # both curves are drawn: clearly blue-ish (k) and red-ish (N) pixels exist
    r, b = px[..., 0], px[..., 2]
    assert ((b > r + 60) & (b > 120)).sum() > 200
    assert ((r > b + 60) & (r > 120)).sum() > 200


def test_experiment_is_reproducible_for_a_seed(experiment, tmp_path):
    _, doc = experiment
    out = tmp_path / 'again'
    assert main(['experiment', '--engine', 'inprocess', '--seed', '3', '--out', str(out)]) == 0
    again = json.loads((out / 'results.json').read_text())
    assert again['episodes'] == doc['episodes']


# ---------------------------------------------------------------------------
# --test FILE, --random-sets K, --seeds


def test_test_option_runs_the_test_phase_on_that_file(tmp_path):
    stress = REPO / 'config/scenarios/stress.yaml'
    out = tmp_path / 'out'
    assert main(['experiment', '--engine', 'inprocess', '--seed', '1', '--test', str(stress),
                 '--out', str(out)]) == 0
    doc = json.loads((out / 'results.json').read_text())
    test = [e for e in doc['episodes'] if e['phase'] == 'test']
    assert [e['scenario'] for e in test] == _names(stress)
    assert {e['test_set'] for e in test} == {'stress'}
    assert doc['summary']['test_files'] == {'stress': str(stress)}
    assert list(doc['summary']['test_sets']) == ['stress']
    assert _names(REPO / 'config/scenarios/random.yaml')[0] not in {e['scenario'] for e in test}
    assert (out / 'knowledge' / 'experienced.json').is_file()


@pytest.fixture(scope='module')
def seeds_run(tmp_path_factory):
    out = tmp_path_factory.mktemp('seeds') / 'out'
    rc = main(['experiment', '--engine', 'inprocess', '--seeds', '0-2', '--random-sets', '1',
               '--out', str(out)])
    assert rc == 0
    return out, json.loads((out / 'results.json').read_text())


def _leaves(d, prefix=()):
    """(path, value) of every number (booleans as 0/1) in a nested summary."""
    if isinstance(d, dict):
        for k, v in d.items():
            yield from _leaves(v, prefix + (k,))
    elif isinstance(d, (int, float)) and d is not None:
        yield prefix, float(d)


def _at(d, path):
    for k in path:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def test_seeds_write_one_row_per_seed(seeds_run):
    out, doc = seeds_run
    s = doc['summary']
    assert s['seeds'] == [0, 1, 2]
    assert [row['seed'] for row in s['per_seed']] == [0, 1, 2]
    for seed, row in zip((0, 1, 2), s['per_seed']):
        sub = json.loads((out / f'seed-{seed}' / 'results.json').read_text())
        assert sub['summary'] == row                       # the row is that seed's own summary
        mine = [e for e in doc['episodes'] if e['seed'] == seed]
        assert mine == sub['episodes']
        assert row == summarize(mine, **{k: v for k, v in row.items()
                                         if k not in ('episodes', 'phases', 'partition_agreement',
                                                      'path_over_shortest', 'test_sets')})
        assert list(row['test_sets']) == ['random', 'random-s1000']
    # the random training order comes from the seed: three different orders
    orders = {tuple(e['scenario'] for e in doc['episodes']
                    if e['seed'] == seed and e['phase'] == 'train-random') for seed in (0, 1, 2)}
    assert len(orders) == 3
    table = (out / 'report.md').read_text().split('## Per seed')[1].split('\n## ')[0]
    rows = [line for line in table.splitlines() if re.match(r'\| \d+ \|', line)]
    assert [int(r.split('|')[1]) for r in rows] == [0, 1, 2]
    for r, row in zip(rows, s['per_seed']):
        cells = [c.strip() for c in r.strip().strip('|').split('|')]
        assert int(cells[1]) == row['phases']['train-organized']['classes']
        assert int(cells[2]) == row['phases']['train-random']['classes']
        assert int(cells[5]) == row['phases']['train-random']['k_plateau_sample']
        assert cells[7] == (f"{row['test_sets']['random-s1000']['new_classes']} / "
                            f"{row['test_sets']['random-s1000']['solved_from_experience']}")


def test_seeds_mean_and_sd_agree_with_the_rows(seeds_run):
    _, doc = seeds_run
    s = doc['summary']
    rows, mean, sd = s['per_seed'], s['mean'], s['sd']
    # the claims, one by one, with the standard library
    for path in (('phases', 'train-organized', 'classes'), ('phases', 'train-random', 'classes'),
                 ('partition_agreement', 'adjusted_rand_index'),
                 ('phases', 'train-random', 'k_max_sample'),
                 ('phases', 'train-random', 'k_plateau_sample'),
                 ('phases', 'test', 'new_classes'), ('phases', 'test', 'solved_from_experience'),
                 ('test_sets', 'random-s1000', 'new_classes'),
                 ('test_sets', 'random-s1000', 'solved_from_experience'),
                 ('path_over_shortest', 'with_experience')):
        vals = [_at(r, path) for r in rows]
        assert _at(mean, path) == pytest.approx(statistics.mean(vals)), path
        assert _at(sd, path) == pytest.approx(statistics.stdev(vals)), path
    # every number of one row has its mean and sd, the same keys as a row
    assert set(mean) == set(rows[0]) and set(sd) >= {'phases', 'test_sets'}
    for path, _ in _leaves(rows[0]):
        vals = [v for v in (_at(r, path) for r in rows) if v is not None]
        assert _at(mean, path) == pytest.approx(float(np.mean(vals))), path
        if len(vals) < 2:
            assert _at(sd, path) is None, path
            continue
        assert _at(sd, path) == pytest.approx(float(np.std(vals, ddof=1)), abs=1e-12), path
    # a claim that varies over the seeds has a positive sd (the numbers are not copied)
    assert any(_at(sd, p) > 0 for p, _ in _leaves(rows[0]) if p[0] == 'phases')


def test_seeds_report_prints_mean_and_sd(seeds_run):
    out, doc = seeds_run
    s = doc['summary']
    table = parse_report_table((out / 'report.md').read_text())
    assert set(table) == set(ROW_LABELS)
    m, d = s['mean']['phases']['train-random'], s['sd']['phases']['train-random']
    assert _num(table['classes_random']) == pytest.approx(m['classes'], abs=5e-4)
    assert _num(table['classes_random'], 1) == pytest.approx(d['classes'], abs=5e-4)
    assert _num(table['k_plateau_sample_random']) == pytest.approx(m['k_plateau_sample'], abs=5e-4)
    t = s['mean']['phases']['test']
    assert _num(table['new_classes_test']) == pytest.approx(t['new_classes'], abs=5e-4)


def test_seeds_episodes_carry_seed_and_test_set(seeds_run):
    out, doc = seeds_run
    eps = doc['episodes']
    for seed in (0, 1, 2):
        mine = [e for e in eps if e['seed'] == seed]
        assert [e['test_set'] for e in mine] == [None] * \
            268 + ['random'] * 20 + ['random-s1000'] * 20
        assert all(e['phase'] == 'test' for e in mine if e['test_set'])
    generated = out / 'scenarios' / 'random-s1000.yaml'
    from artplan_ros.core.generator import generate_random_set
    from artplan_ros.core.scenarios import load_scenarios
    assert load_scenarios(generated) == generate_random_set(1000)
    assert [e['scenario'] for e in eps if e['test_set']
            == 'random-s1000'][:20] == _names(generated)
    with open(out / 'knowledge.csv', newline='') as f:
        rows = list(csv.DictReader(f))
    assert [(int(r['seed']), r['test_set'] or None) for r in rows] == [
        (e['seed'], e['test_set']) for e in eps]


def _band_pixels(path: Path) -> int:
    """Pixels of the k band's colour over white: tab:blue (31, 119, 180) at alpha 0.25."""
    with Image.open(path) as im:
        px = np.asarray(im.convert('RGB'), dtype=int)
    return int((np.abs(px - np.array([199, 221, 236])).max(axis=2) <= 4).sum())


@pytest.mark.parametrize('name', FIGS)
def test_seeds_figures_draw_the_spread(seeds_run, name, tmp_path):
    from artplan_ros.plots import FIGURES, plot_experiment
    out, doc = seeds_run
    with Image.open(out / name) as im:
        px = np.asarray(im.convert('RGB'), dtype=float)
    r, b = px[..., 0], px[..., 2]
    assert ((b > r + 60) & (b > 120)).sum() > 200          # mean k line
    assert ((r > b + 60) & (r > 120)).sum() > 200          # mean N line
    if name != 'fig7_random.png':
        return
    # the band, where the seed changes the run most (the training order): far more
    # band-coloured area than seed 0's own figure (a line, no band)
    one = plot_experiment([e for e in doc['episodes'] if e['seed'] == 0], tmp_path)
    assert [p.name for p in one] == [f for f, _, _ in FIGURES]
    assert _band_pixels(out / name) > 20 * max(_band_pixels(tmp_path / name), 50)


def test_adjusted_rand_index_equals_sklearns_on_random_labelings():
    """results.adjusted_rand_index (own code, no sklearn import) against the library itself."""
    from artplan_ros.results import adjusted_rand_index

    rng = np.random.default_rng(16)
    for trial in range(500):
        n = int(rng.integers(1, 60))
        a = rng.integers(0, int(rng.integers(1, 9)), n)
        b = (a * 5 + 1) % 7 if trial % 4 == 0 else rng.integers(0, int(rng.integers(1, 9)), n)
        assert adjusted_rand_index(list(a), list(b)) == pytest.approx(
            adjusted_rand_score(a, b), abs=1e-12), (a, b)


def test_initiated_network_is_kept_per_inputs_and_equals_a_fresh_one(tmp_path):
    """
    The initiated knowledge from code_cache is the bytes a fresh initiation writes.

    And a change of the recognizer's parameters is a new answer, not the cached one.
    """
    from artplan_ros.core.vision import VisionSensor
    from artplan_ros.experiment import _initiated_bytes, core_params, initiate_knowledge, \
        read_scenarios

    training = read_scenarios(REPO / 'config/scenarios/training.yaml')
    params = core_params()
    first = initiate_knowledge(training, tmp_path / 'a.json', params).read_bytes()
    again = initiate_knowledge(training, tmp_path / 'b.json', params).read_bytes()
    views = VisionSensor(**params.get('vision', {})).structure_views(training)
    fresh = _initiated_bytes(views, params.get('recognizer', {}))
    assert first == again == fresh
    other = {**params, 'recognizer': {**params.get('recognizer', {}), 'rho': 0.5}}
    changed = initiate_knowledge(training, tmp_path / 'c.json', other).read_bytes()
    assert changed == _initiated_bytes(views, other['recognizer']) and changed != first
    assert load_knowledge(tmp_path / 'c.json').art.rho == 0.5


def test_figures_drawn_ahead_are_the_figures_of_the_results(experiment, tmp_path):
    """The graph's figures drawn from the progress rows equal plot_experiment's of results.json."""
    from artplan_ros.cli import _FiguresAhead
    from artplan_ros.graph import result_from_dict
    from artplan_ros.plots import plot_experiment

    out, doc = experiment
    ahead = _FiguresAhead(lambda phase, total: (None, lambda: None))
    by_run: dict[str, list] = {}
    for e in doc['episodes']:          # the run names of the default experiment: its phases
        by_run.setdefault(e['phase'], []).append(e)
    assert set(by_run) == {'train-organized', 'train-random', 'test'}
    for run, rows in by_run.items():
        update, close = ahead(run, len(rows))
        for row in rows:
            update(result_from_dict(row))
        close()
    drawn = ahead.result()
    assert drawn is not None and list(drawn) == list(FIGS)
    for path in plot_experiment(doc['episodes'], tmp_path):
        assert drawn[path.name] == path.read_bytes() == (out / path.name).read_bytes()


_WORKER_SCRIPT = """
import json, sys
from pathlib import Path
from artplan_ros.figure_worker import FigureWorker
worker = FigureWorker.start()
assert worker is not None, 'no fork in a one-thread process'
from artplan_ros.cli import _FiguresAhead
from artplan_ros.graph import result_from_dict
episodes = json.loads(Path(sys.argv[1]).read_text())['episodes']
ahead = _FiguresAhead(lambda phase, total: (None, lambda: None), worker)
for phase in ('train-organized', 'train-random', 'test'):   # as run_experiment calls it
    rows = [e for e in episodes if e['phase'] == phase]
    update, close = ahead(phase, len(rows))
    for row in rows:
        update(result_from_dict(row))
    close()
drawn = ahead.result()
for name, png in drawn.items():
    (Path(sys.argv[2]) / name).write_bytes(png)
print(' '.join(drawn))
"""


def test_a_forked_figure_worker_draws_the_figures_of_the_results(experiment, tmp_path):
    """The in-process experiment's helper (through _FiguresAhead) draws plot_experiment's PNGs."""
    import subprocess
    import sys

    from artplan_ros.plots import plot_experiment

    out, doc = experiment
    p = subprocess.run([sys.executable, '-c', _WORKER_SCRIPT, str(out / 'results.json'),
                        str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == list(FIGS)
    for path in plot_experiment(doc['episodes'], tmp_path / 'here'):
        assert (tmp_path / path.name).read_bytes() == path.read_bytes()
