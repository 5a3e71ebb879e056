# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Our FuzzyART gives exactly artlib's FuzzyART labels (python and C++ backends), issue 4 point 4.

Both get the same prepared data: artlib's prepare_data after set_data_bounds(0, 1)
(so a cell occupied in every grid is not scaled to 0), which equals our complement_code.
"""

from __future__ import annotations

from pathlib import Path

from artplan_ros.core.art import complement_code, FuzzyART
import numpy as np
import pytest

artlib = pytest.importorskip('artlib')
from artlib import FuzzyART as ArtlibFuzzyART  # noqa: E402, I100

try:
    from artlib.optimized.backends.cpp.FuzzyART import FuzzyART as ArtlibCppFuzzyART
except ImportError:  # pragma: no cover - the C++ backend is part of the artlib wheel
    ArtlibCppFuzzyART = None

REPO = Path(__file__).resolve().parents[2]
TRAINING = REPO / 'config' / 'scenarios' / 'training.yaml'
CONFIGS = [(rho, beta) for rho in (0.5, 0.7, 0.9) for beta in (1.0, 0.1)]


def generated_grids(count: int = 200, size: int = 20, seed: int = 4) -> np.ndarray:
    """Bars and boxes at random places, plus a few grids that share occupied cells."""
    rng = np.random.default_rng(seed)
    X = np.zeros((count, size, size), dtype=np.uint8)
    for g in X:
        for _ in range(rng.integers(1, 4)):
            r, c = rng.integers(0, size - 2, 2)
            h, w = rng.integers(1, 4), rng.integers(2, 10)
            g[r:r + h, c:c + w] = 1
    X[:, size - 1, :] = 1          # a row occupied in every grid: the set_data_bounds case
    return X


def training_views() -> np.ndarray:
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.core.vision import VisionSensor
    return VisionSensor().structure_views(load_scenarios(TRAINING))


def _datasets():
    sets = [('generated', generated_grids())]
    if TRAINING.exists():
        sets.append(('training', training_views()))
    return sets


def artlib_prepared(cls, grids: np.ndarray, rho: float, alpha: float, beta: float):
    flat = grids.reshape(len(grids), -1).astype(np.float64)
    net = cls(rho=rho, alpha=alpha, beta=beta)
    net.set_data_bounds(np.zeros(flat.shape[1]), np.ones(flat.shape[1]))
    return net, net.prepare_data(flat)


@pytest.mark.parametrize('name,grids', _datasets(), ids=lambda v: v if isinstance(v, str) else '')
def test_prepared_data_is_the_same(name, grids):
    _, theirs = artlib_prepared(ArtlibFuzzyART, grids, 0.5, 1e-3, 1.0)
    np.testing.assert_array_equal(complement_code(grids), theirs)
    # the trap: artlib's own bounds would zero a cell occupied in every grid
    naive = ArtlibFuzzyART(
        0.5, 1e-3, 1.0).prepare_data(grids.reshape(len(grids), -1).astype(float))
    assert name != 'generated' or not np.array_equal(naive, theirs)


@pytest.mark.parametrize('alpha', [1e-3, 1e-10])
@pytest.mark.parametrize('rho,beta', CONFIGS)
@pytest.mark.parametrize('name,grids', _datasets(), ids=lambda v: v if isinstance(v, str) else '')
def test_labels_equal_artlib(name, grids, rho, beta, alpha):
    backends = [('python', ArtlibFuzzyART)]
    if ArtlibCppFuzzyART is not None:
        backends.append(('c++', ArtlibCppFuzzyART))
    ours = FuzzyART(rho=rho, alpha=alpha, beta=beta)
    for order_seed in (None, 1):
        X = grids if order_seed is None else grids[np.random.default_rng(
            order_seed).permutation(len(grids))]
        labels = ours.fit(complement_code(X))
        for backend, cls in backends:
            net, coded = artlib_prepared(cls, X, rho, alpha, beta)
            net.fit(coded)
            ref = np.asarray(net.labels_)
            print(f'parity {name} rho={rho} beta={beta} alpha={alpha} order={order_seed} '
                  f'{backend}: '
                  f'{ours.n_classes} vs {len(net.W)} classes, labels '
                  f'equal={np.array_equal(labels, ref)}')
            np.testing.assert_array_equal(labels, ref, err_msg=f'{backend} labels differ')
            assert ours.n_classes == len(net.W)
            np.testing.assert_allclose(ours.weights, np.asarray(net.W), rtol=0, atol=1e-12)


def test_parity_would_catch_a_wrong_tie_break():
    """The comparison can fail: breaking T ties to the higher index changes the labels."""
    grids = generated_grids(60)
    coded = complement_code(grids)
    net, theirs = artlib_prepared(ArtlibFuzzyART, grids, 0.5, 1e-10, 1.0)
    net.fit(theirs)
    ours = FuzzyART(rho=0.5, alpha=1e-10, beta=1.0)
    ours.fit(coded)
    # classify each sample against a copy whose neurons are reversed: ties now go the other way
    W = ours.weights
    rev = FuzzyART.from_state({**ours.to_state(), 'weights': W[::-1].copy(),
                               'counts': ours.counts[::-1].copy()})
    a = ours.classify_many(coded)
    b = rev.classify_many(coded)
    b = np.where(b >= 0, ours.n_classes - 1 - b, b)
    assert not np.array_equal(a, b), 'no T ties in this data: the tie-break is untested'
