# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The paper's claims for the modified fuzzy ART (sec. 3.2, 5), against standard fuzzy ART.

Run with ``pytest -s`` to see the numbers. Data: the default training structures
(config/scenarios/training.yaml, as the robot sees them through
VisionSensor.structure_view) and a set of six paradigms generated here.
Networks: the paper's reading (ShadowedART's defaults) and, beyond the paper,
the registered recognizer (core.art.REGISTERED_PARAMS: structures centred before
shadowing). Every claim is tested on both; only the registered one reaches the
issue's 90 % for translation and rotation.
"""

from __future__ import annotations

import itertools
from pathlib import Path

from artplan_ros.core.art import complement_code, FuzzyART, REGISTERED_PARAMS, ShadowedART
import numpy as np
import pytest
from scipy import ndimage
from sklearn.metrics import adjusted_rand_score

REPO = Path(__file__).resolve().parents[2]
TRAINING = REPO / 'config' / 'scenarios' / 'training.yaml'
N_RANDOM_ORDERS = 10
SHIFTS = [(k * a, k * b) for k in (1, 2) for a in (-1, 0, 1)
          for b in (-1, 0, 1) if (a, b) != (0, 0)]
ANGLES = (-15, -10, -5, 5, 10, 15)


def fuzzy_baseline() -> FuzzyART:
    """Return standard fuzzy ART with a class count of the same order (19 on training views)."""
    return FuzzyART(rho=0.9, alpha=1e-3, beta=1.0)


def generated_set(seed: int = 7, per: int = 20, n: int = 20):
    """Return six paradigms of our own (bar, cup, gate, ell, pillars, steps), varied in place."""
    rng = np.random.default_rng(seed)
    maps, kinds = [], []
    for kind in ('bar', 'cup', 'gate', 'ell', 'pillars', 'steps'):
        seen = set()
        while len([k for k in kinds if k == kind]) < per:
            g = np.zeros((n, n), dtype=np.uint8)
            r, c = int(rng.integers(6, 11)), int(rng.integers(8, 12))
            a, b = int(rng.integers(2, 5)), int(rng.integers(2, 5))
            if kind == 'bar':
                g[r:r + int(rng.integers(1, 3)), c - a:c + b + 1] = 1
            elif kind == 'cup':
                d = int(rng.integers(3, 6))
                g[r, c - a:c + b + 1] = 1
                g[r:r + d, c - a] = 1
                g[r:r + d, c + b] = 1
            elif kind == 'gate':
                w = int(rng.integers(2, 4))
                g[r, :c - 1] = 1
                g[r, c - 1 + w:] = 1
            elif kind == 'ell':
                g[r, c - a:c + b + 1] = 1
                g[r:r + int(rng.integers(3, 6)), c + b if rng.random() < 0.5 else c - a] = 1
            elif kind == 'pillars':
                h = int(rng.integers(3, 6))
                g[r:r + h, c - a - 1:c - a + 1] = 1
                g[r:r + h, c + b:c + b + 2] = 1
            else:
                g[r + 3, c - a:c + 1] = 1
                g[r, c:c + b + 3] = 1
            key = g.tobytes()
            if key in seen:
                continue
            seen.add(key)
            maps.append(g)
            kinds.append(kind)
    return np.array(maps), np.array(kinds)


def training_set():
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.core.vision import VisionSensor
    scen = load_scenarios(TRAINING)
    return VisionSensor().structure_views(scen), np.array([s.paradigm for s in scen])


DATASETS = ['training', 'generated']
PRESETS = {'paper': {}, 'registered': REGISTERED_PARAMS}


@pytest.fixture(scope='module', params=DATASETS)
def data(request):
    if request.param == 'training':
        if not TRAINING.exists():
            pytest.skip('config/scenarios/training.yaml not generated yet')
        X, y = training_set()
    else:
        X, y = generated_set()
    return request.param, X, y


@pytest.fixture(scope='module', params=list(PRESETS))
def preset(request):
    return request.param


def fit_shadowed(X, preset='paper'):
    net = ShadowedART(**PRESETS[preset])
    return net, net.fit(X)


def fit_fuzzy(X):
    net = fuzzy_baseline()
    return net, net.fit(complement_code(X))


def shift(x, dr, dc):
    """Translate by (dr, dc) cells; cells leaving the matrix are lost, new ones are free."""
    out = np.zeros_like(x)
    n, m = x.shape
    rs, re, cs, ce = max(dr, 0), min(n, n + dr), max(dc, 0), min(m, m + dc)
    out[rs:re, cs:ce] = x[rs - dr:re - dr, cs - dc:ce - dc]
    return out


def rotate(x, angle):
    """Rotate about the centre, nearest-neighbour rasterised."""
    return ndimage.rotate(x, angle, reshape=False, order=0, mode='constant', cval=0)


def orders(P, seed=0):
    rng = np.random.default_rng(seed)
    return [np.arange(P)] + [rng.permutation(P) for _ in range(N_RANDOM_ORDERS)]


def order_runs(fit, X):
    runs = []
    for o in orders(len(X)):
        net, lab = fit(X[o])
        full = np.empty(len(X), dtype=np.int64)
        full[o] = lab
        runs.append((net.n_classes, full))
    aris = [adjusted_rand_score(a[1], b[1]) for a, b in itertools.combinations(runs, 2)]
    return [r[0] for r in runs], min(aris)


_CACHE: dict = {}


def order_numbers(name, X, preset):
    key = ('orders', name, preset)
    if key not in _CACHE:
        _CACHE[key] = (order_runs(lambda Xo: fit_shadowed(
            Xo, preset), X), order_runs(fit_fuzzy, X))
    return _CACHE[key]


def test_order_invariance(data, preset):
    name, X, _ = data
    (counts, min_ari), (f_counts, f_min_ari) = order_numbers(name, X, preset)
    print(f'\n[{name}] shadowed ART ({preset}) classes per order (organised first): {counts}, '
          f'min ARI {min_ari:.3f}')
    print(f'[{name}] fuzzy ART    classes per order (organised first): {f_counts}, min ARI '
          f'{f_min_ari:.3f}')
    assert len(set(counts)) == 1, f'class count depends on the order: {counts}'
    assert min_ari >= 0.9
    assert f_min_ari < min_ari, 'standard fuzzy ART agrees as well: the comparison shows nothing'


def test_order_invariance_can_fail(data):
    """Without CCS (plain presentation order) the same network does depend on the order."""
    name, X, _ = data

    def no_ccs(Xo):
        net = ShadowedART(beta=0.5)
        return net, net.learn_many(Xo)

    counts, min_ari = order_runs(no_ccs, X)
    print(f'\n[{name}] shadowed ART without CCS, beta 0.5: classes {counts}, min ARI '
          f'{min_ari:.3f}')
    assert len(set(counts)) > 1 or min_ari < 0.9


def transform_rates(net, X, prepare=lambda a: a):
    base = net.classify_many(prepare(X))
    rates = {}
    for kind, moved in (('shift', [np.array([shift(x, *s) for x in X]) for s in SHIFTS]),
                        ('rotation', [np.array([rotate(x, a) for x in X]) for a in ANGLES])):
        hits = [net.classify_many(prepare(M)) == base for M in moved]
        rates[kind] = float(np.mean(hits))
    return rates


def rates_for(name, X, preset):
    key = ('rates', name, preset)
    if key not in _CACHE:
        net, _ = fit_shadowed(X, preset)
        fnet, _ = fit_fuzzy(X)
        _CACHE[key] = (transform_rates(net, X), transform_rates(fnet, X, complement_code))
    return _CACHE[key]


def test_translation_and_rotation_beat_fuzzy_art(data, preset):
    name, X, _ = data
    ours, fuzzy = rates_for(name, X, preset)
    print(f"\n[{name}] shift by 1-2 cells (16 moves): shadowed ({preset}) {ours['shift']:.3f}, "
          f"fuzzy {fuzzy['shift']:.3f}")
    print(f"[{name}] rotation <= 15 deg (6 angles):  shadowed ({preset}) {ours['rotation']:.3f}, "
          f"fuzzy {fuzzy['rotation']:.3f}")
    assert ours['shift'] > fuzzy['shift'] and ours['rotation'] > fuzzy['rotation']


def failure_causes(net, X, moved):
    """
    Count why moved samples miss their original's class.

    Where a moved sample misses its original's class: no class resonates (vigilance),
    another class wins while the original's T is below rho, or another class beats a
    still resonating original.
    """
    base = net.classify_many(X)
    W = net.weights
    none = below = beaten = total = 0
    for M in moved:
        lab = net.classify_many(M)
        Ms = net.shadow(M).reshape(len(M), -1)
        miss = lab != base
        T = (np.minimum(Ms[:, None], W).sum(2) / np.maximum(Ms[:, None], W).sum(2))
        t_orig = T[np.arange(len(M)), base]
        none += int((miss & (lab < 0)).sum())
        below += int((miss & (lab >= 0) & (t_orig < net.rho)).sum())
        beaten += int((miss & (lab >= 0) & (t_orig >= net.rho)).sum())
        total += len(M)
    return none / total, below / total, beaten / total


@pytest.mark.parametrize('preset', [
    pytest.param('paper', marks=pytest.mark.xfail(
        strict=True, reason="the paper's reading stays below 90 % (see docs/paper-readings.md)")),
    'registered'])
def test_translation_and_rotation_reach_90_percent(data, preset):
    name, X, _ = data
    ours, _ = rates_for(name, X, preset)
    net, _ = fit_shadowed(X, preset)
    for kind, moved in (('shift', [np.array([shift(x, *s) for x in X]) for s in SHIFTS]),
                        ('rotation', [np.array([rotate(x, a) for x in X]) for a in ANGLES])):
        none, below, beaten = failure_causes(net, X, moved)
        print(f'\n[{name}] ({preset}) {kind} misses: no class {none:.3f}, other class with '
              f'original below rho '
              f'{below:.3f}, original beaten while resonating {beaten:.3f}')
    assert ours['shift'] >= 0.9 and ours['rotation'] >= 0.9


def test_no_forgetting(data, preset):
    name, X, _ = data
    net, labels = fit_shadowed(X, preset)
    again = net.classify_many(X)
    fnet, flabels = fit_fuzzy(X)
    f_lost = int((fnet.classify_many(complement_code(X)) != flabels).sum())
    lost = int((again != labels).sum())
    print(f'\n[{name}] samples no longer triggering their class: shadowed ({preset}) '
          f'{lost}/{len(X)}, '
          f'fuzzy {f_lost}/{len(X)}')
    assert lost == 0


def test_forgetting_check_can_fail():
    """A fast learning rate drags the weights away: the same check then finds lost samples."""
    X, _ = generated_set()
    net = ShadowedART(beta=0.9, c_max=8)
    labels = net.fit(X)
    assert (net.classify_many(X) != labels).any()


def test_density(data, preset):
    """Check that inverting obstacle and free cells leaves the ARI of a sparse set unchanged."""
    name, X, y = data
    assert X.mean() < 0.2
    scores = {}
    kw = PRESETS[preset]
    for label, make in ((f'shadowed ({preset})', lambda: ShadowedART(**kw)),
                        (f'shadowed ({preset}) polarity=obstacle',
                         lambda: ShadowedART(**kw, polarity='obstacle'))):
        a = adjusted_rand_score(y, make().fit(X))
        b = adjusted_rand_score(y, make().fit(1 - X))
        scores[label] = (a, b)
    fa = adjusted_rand_score(y, fit_fuzzy(X)[1])
    fb = adjusted_rand_score(y, fit_fuzzy(1 - X)[1])
    for label, (a, b) in scores.items():
        print(f'\n[{name}] ARI(classes, paradigms) {label}: sparse {a:.3f}, inverted {b:.3f}')
    print(f'[{name}] ARI(classes, paradigms) fuzzy ART: sparse {fa:.3f}, inverted {fb:.3f}')
    a, b = scores[f'shadowed ({preset})']
    assert abs(a - b) <= 0.05
    a, b = scores[f'shadowed ({preset}) polarity=obstacle']
    assert abs(a - b) > 0.05, 'the literal reading is density-blind too: the test shows nothing'
