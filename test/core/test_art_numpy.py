# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
ShadowedART's numpy backend (core/art_numpy.py) against the kernels and the reference.

Both backends run the same fits, learns and classifies on random and generated
structures: labels, Recognitions (choices bit for bit), CCS centres and weights must be
those of the reference of test_art_reference.py (weights within 1e-12) and each other's;
a network passed from one backend to the other mid-way goes on as either alone; 'auto'
picks numpy only for one-sample calls on small networks while numba is not loaded, and a
process that learns and classifies with it never imports numba.
"""

from __future__ import annotations

import subprocess
import sys

from artplan_ros.core import art_numpy
from artplan_ros.core.art import ShadowedART
import numpy as np
import pytest
from test_art_reference import CONFIGS, random_structures, Reference, TRAINING, training_views

REPO = TRAINING.parents[2]


def run(kw, backend, X, probe):
    """Fit on X, then classify and learn each probe sample; (labels, Recognitions, net)."""
    net = ShadowedART(**kw)
    net.backend = backend
    labels = list(net.fit(X))
    recs = []
    for x in probe:
        recs += [net.classify(x), net.learn(x)]
    return labels, recs, net


def check_against_reference(kw, X, probe):
    ref = Reference(**kw)
    want = ref.fit(X)
    want_probe = []
    for x in probe:
        want_probe += [ref.classify(x), ref.learn(x)]
    got = {b: run(kw, b, X, probe) for b in ('numpy', 'numba')}
    for labels, recs, net in got.values():
        assert labels == want
        assert [r.class_id for r in recs] == want_probe
        np.testing.assert_allclose(net.weights, np.array(ref.W), rtol=0, atol=1e-12)
    (_, ra, na), (_, rb, nb) = got['numpy'], got['numba']
    assert ra == rb                                     # choices bit for bit, new classes, N
    np.testing.assert_array_equal(na.centres_, nb.centres_)
    np.testing.assert_allclose(na.weights, nb.weights, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(na.counts, nb.counts)
    assert na.n_samples == nb.n_samples
    return na


@pytest.mark.parametrize('name', list(CONFIGS))
@pytest.mark.parametrize('seed', [0, 1, 2])
def test_random_structures_both_backends_match_the_reference(name, seed):
    net = check_against_reference(CONFIGS[name], random_structures(seed),
                                  random_structures(seed + 100, P=12))
    assert 1 < net.n_classes


@pytest.mark.skipif(not TRAINING.exists(), reason='config/scenarios/training.yaml not generated')
@pytest.mark.parametrize('name', ['paper', 'registered', 'recognizer defaults'])
def test_generated_structures_both_backends_match_the_reference(name):
    X = training_views()
    check_against_reference(CONFIGS[name], X[:30], X[30:])


def test_the_comparison_notices_a_wrong_learning_rule(monkeypatch):
    """The same check fails when the numpy learning rule is off by a little."""
    def wrong(net, k, x, beta, printed):
        net._W[k] = net._W[k] + 1.01 * beta * (x - net._W[k])
        net._WB[k, 0] = np.nan
        net._counts[k] += 1
    monkeypatch.setattr(art_numpy, '_learn', wrong)
    with pytest.raises(AssertionError):
        check_against_reference({'rho': 0.5, 'beta': 0.3}, random_structures(0),
                                random_structures(100, P=12))


def test_a_network_changing_backend_mid_way_goes_on_as_either_alone(monkeypatch):
    """
    Check a network passed between the backends (and through a saved state).

    A third of the samples in each backend in turn, the state saved and loaded (its sums
    restored by the numpy backend) after the first third: the labels and weights of the
    kernels alone, so each backend leaves |W| and the block sums usable by the other.
    """
    kw = {'rho': 0.55, 'beta': 0.2}
    X = random_structures(8, P=60)
    alone = ShadowedART(**kw)
    alone.backend = 'numba'
    want = [alone.learn(x).class_id for x in X]
    assert alone.n_classes >= 8                          # enough for the block bounds
    for backends in (('numba', 'numpy', 'numba'), ('numpy', 'numba', 'numpy')):
        net, got = ShadowedART(**kw), []
        for i, backend in enumerate(backends):
            if i == 1:
                monkeypatch.setattr(ShadowedART, 'backend', 'numpy')
                net = ShadowedART.from_state(net.to_state())
                monkeypatch.undo()
            net.backend = backend
            got += [net.learn(x).class_id for x in X[20 * i:20 * i + 20]]
        assert got == want, backends
        np.testing.assert_allclose(net.weights, alone.weights, rtol=0, atol=1e-12)


def test_auto_uses_numpy_for_one_sample_on_small_networks_only():
    net = ShadowedART()
    net.learn(np.eye(10, dtype=np.uint8))
    from artplan_ros.core import jit
    loaded = jit.loaded()
    assert art_numpy.uses_numpy(net, 1) == (not loaded)
    assert art_numpy.uses_numpy(net, 50) == (not loaded)
    big = ShadowedART()
    big._N, big._dim = art_numpy.AUTO_LIMIT // 100 + 1, 100
    assert not art_numpy.uses_numpy(big, 1)               # one sample, a large network
    assert art_numpy.uses_numpy(big, 2) == (not loaded)   # a batch: a larger budget
    assert not art_numpy.uses_numpy(big, art_numpy.AUTO_BATCH_LIMIT // big._N // 100 + 1)
    net.backend = big.backend = 'numpy'
    assert art_numpy.uses_numpy(net, 5) and art_numpy.uses_numpy(big, 1000)
    net.backend = 'numba'
    assert not art_numpy.uses_numpy(net, 1)
    net.backend = 'fast'
    with pytest.raises(ValueError, match='backend'):
        net.learn(np.eye(10, dtype=np.uint8))


def test_a_process_learning_and_classifying_small_networks_never_imports_numba():
    """A fresh process: a fit, samples learned, a state loaded, classified: no numba."""
    code = '\n'.join([
        'import sys',
        'import numpy as np',
        'from artplan_ros.core.art import ShadowedART, RECOGNIZER_DEFAULTS',
        'rng = np.random.default_rng(0)',
        'X = (rng.random((40, 20, 20)) < 0.1).astype(np.uint8)',
        'net = ShadowedART(**dict(RECOGNIZER_DEFAULTS, rho=0.95))',
        'net.fit(X[:20])',
        'a = [net.learn(x).class_id for x in X[:20]]',
        'net = ShadowedART.from_state(net.to_state())',
        'a += [net.classify(x).class_id for x in X[20:]]',
        "print(max(a), 'numba' in sys.modules)",
    ])
    out = subprocess.run([sys.executable, '-c', code], cwd=REPO, capture_output=True,
                         text=True, timeout=120, check=True).stdout.split()
    assert int(out[0]) >= 1 and out[1] == 'False'
