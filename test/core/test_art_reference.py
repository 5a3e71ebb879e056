# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The compiled ShadowedART against a straightforward reference of the same equations.

The reference below is written from the paper's steps as the code reads them
(docs/paper-readings.md), in plain numpy loops and without any of the
package's helpers: the structure (minority polarity, centroid registration),
the shadow transform by brute-force distances, CCS (eqs. 3-5) recomputed from
scratch at every step, the choice T = |x* ^ W| / |x* v W| (eqs. 6-8) over
every neuron, the best one (eq. 9) triggered if T >= rho (step 11), a new
neuron W = x* otherwise (step 12, eq. 10), and the learning rule (eqs. 11-14,
or the text's w + beta (x* - w)). Sums run left to right (np.cumsum), as the
kernel's loops do, so labels must be identical and weights equal within 1e-12.
"""

from __future__ import annotations

import copy
from pathlib import Path

from artplan_ros.core.art import RECOGNIZER_DEFAULTS, REGISTERED_PARAMS, ShadowedART
import numpy as np
import pytest

TRAINING = Path(__file__).resolve().parents[2] / 'config' / 'scenarios' / 'training.yaml'
TIE = 1e-12


class Reference:
    """The same equations, one sample and one neuron at a time."""

    def __init__(self, rho=0.5, beta=0.03, c_max=256, shadow_depth=3, shadow_decay=0.6,
                 first_centre='min', update='text', shadow_metric='chessboard',
                 polarity='minority', registration='none'):
        self.rho, self.beta, self.c_max = rho, beta, c_max
        self.depth, self.decay, self.first = shadow_depth, shadow_decay, first_centre
        self.update, self.metric = update, shadow_metric
        self.polarity, self.registration = polarity, registration
        self.W: list[np.ndarray] = []

    # step 4 and its inputs
    def structure(self, x):
        x = np.asarray(x).astype(bool)
        n, m = x.shape
        if self.polarity == 'minority' and x.sum() * 2 > n * m:
            x = ~x
        if self.registration == 'none':
            return x
        out = np.zeros((2 * n - 1, 2 * m - 1), dtype=bool)
        cells = [(r, c) for r in range(n) for c in range(m) if x[r, c]]
        if cells:
            k = len(cells)
            rs, cs = sum(r for r, _ in cells), sum(c for _, c in cells)
            r0, c0 = (2 * rs + k) // (2 * k), (2 * cs + k) // (2 * k)   # round half up
            for r, c in cells:
                out[r + n - 1 - r0, c + m - 1 - c0] = True
        return out

    def shadow(self, s):
        n, m = s.shape
        obstacles = [(r, c) for r in range(n) for c in range(m) if s[r, c]]
        out = np.zeros((n, m))
        for r in range(n):
            for c in range(m):
                if not obstacles:
                    continue
                if self.metric == 'chessboard':
                    d = min(max(abs(r - a), abs(c - b)) for a, b in obstacles)
                else:
                    d = min(abs(r - a) + abs(c - b) for a, b in obstacles)
                if d <= self.depth:
                    out[r, c] = np.power(self.decay, float(d))
        return out.ravel()

    # steps 2-6: CCS
    def centres(self, S, Xs):
        P = len(S)
        keys = [tuple(int(v) for v in s.ravel()) for s in S]     # lexicographic order
        dens = [float(s.sum()) for s in S]                        # eq. 3

        def pick(values, cand, mode='min'):
            finite = [i for i in cand if np.isfinite(values[i])]
            if not finite:
                return min(cand, key=lambda i: (keys[i], i))
            best = (min if mode == 'min' else max)(values[i] for i in finite)
            close = [i for i in finite if abs(values[i] - best) <= TIE * max(1.0, abs(best))]
            return min(close, key=lambda i: (keys[i], i))           # ties: lexicographic first

        c0 = pick(dens, range(P), self.first)
        chosen = [c0]
        while len(chosen) < min(self.c_max, P):
            free = [i for i in range(P) if all(keys[i] != keys[c] for c in chosen)]
            if not free:
                break
            s = {}
            for i in free:                                        # eq. 4, from scratch
                mass = Xs[i].sum()
                s[i] = (sum(float(Xs[i] @ Xs[c]) for c in chosen) / (len(chosen) * mass)
                        if mass > 0 else np.inf)
            chosen.append(pick(s, free))                          # eq. 5
        return chosen

    # steps 8-15
    def choice(self, x):
        T = []
        for w in self.W:                                          # eqs. 6-8
            s_and = np.cumsum(np.minimum(x, w))[-1]
            s_or = np.cumsum(np.maximum(x, w))[-1]
            T.append(s_and / s_or if s_or > 0 else 1.0)
        return T

    def present(self, x, learn=True):
        T = self.choice(x)
        if T and max(T) >= self.rho:
            k = int(np.argmax(T))                                 # eq. 9, ties to the lower k
            if learn:
                w = self.W[k]
                if self.update == 'text':
                    self.W[k] = w + self.beta * (x - w)
                else:
                    new = w.copy()
                    for j in range(len(w)):
                        a, b = x[j], w[j]
                        if a < b:
                            new[j] = (1 - self.beta) * (b - a)    # eq. 11
                        elif a > b and b > 0:
                            new[j] = (1 + self.beta) * (a - b)    # eq. 12
                        elif a > b:
                            new[j] = self.beta * a                # eq. 13
                    self.W[k] = new                               # a == b: eq. 14
            return k
        if not learn:
            return -1
        self.W.append(x.copy())                                   # step 12, eq. 10
        return len(self.W) - 1

    def fit(self, X):
        S = [self.structure(x) for x in X]
        Xs = [self.shadow(s) for s in S]
        self.W = []
        self.centres_ = self.centres(S, Xs)
        for c in self.centres_:                                   # step 7
            self.present(Xs[c])
        return [self.present(x) for x in Xs]                      # step 8

    def learn(self, x):
        return self.present(self.shadow(self.structure(x)))

    def classify(self, x):
        return self.present(self.shadow(self.structure(x)), learn=False)


def random_structures(seed, P=40, n=10):
    """
    Return random rectangle structures with dense, empty and duplicate maps.

    Rectangles on n x n maps; a few dense maps (minority polarity inverts them), one
    empty map and one duplicate (CCS excludes matrices identical to a centre).
    """
    rng = np.random.default_rng(seed)
    X = np.zeros((P, n, n), dtype=np.uint8)
    for x in X[1:]:
        for _ in range(rng.integers(1, 4)):
            r, c = rng.integers(0, n - 1, size=2)
            x[r:r + rng.integers(1, 4), c:c + rng.integers(1, 5)] = 1
    X[2:6] = 1 - X[2:6]
    X[7] = X[9]
    return X


def training_views():
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.core.vision import VisionSensor
    return VisionSensor().structure_views(load_scenarios(TRAINING))[::3]


CONFIGS = {
    'paper': {},
    'printed': {'update': 'printed', 'rho': 0.6, 'beta': 0.2},
    'registered': dict(REGISTERED_PARAMS),
    'recognizer defaults': dict(RECOGNIZER_DEFAULTS),
    'taxicab, obstacle polarity, max first, c_max 5': {
        'shadow_metric': 'taxicab', 'polarity': 'obstacle', 'first_centre': 'max', 'c_max': 5,
        'rho': 0.4, 'beta': 0.5},
}


def compare(kw, X, probe):
    """
    Fit on X, then learn and classify every probe sample: labels equal, weights 1e-12.

    Both backends, each chosen explicitly: 'auto' takes numpy for inputs this small until
    numba's kernels are loaded, so which one a test checked would depend on the tests
    run before it.
    """
    ref = Reference(**kw)
    fit_ref = ref.fit(X)
    fitted = copy.deepcopy(ref)
    for backend in ('numba', 'numpy'):
        fast, ref = ShadowedART(**kw), copy.deepcopy(fitted)
        fast.backend = backend
        fit_fast = fast.fit(X)
        assert list(fast.centres_) == ref.centres_, backend       # CCS, ties included
        assert list(fit_fast) == fit_ref, backend
        np.testing.assert_allclose(fast.weights, np.array(ref.W), rtol=0, atol=1e-12)
        for x in probe:
            assert fast.classify(x).class_id == ref.classify(x), backend
            assert fast.learn(x).class_id == ref.learn(x), backend
        np.testing.assert_allclose(fast.weights, np.array(ref.W), rtol=0, atol=1e-12)
    return fast, ref


@pytest.mark.parametrize('name', list(CONFIGS))
@pytest.mark.parametrize('seed', [0, 1])
def test_random_structures_match_the_reference(name, seed):
    X = random_structures(seed)
    probe = random_structures(seed + 100, P=12)
    fast, _ = compare(CONFIGS[name], X, probe)
    assert 1 < fast.n_classes < len(X) + len(probe)   # neither one class nor all new


@pytest.mark.parametrize('name', ['paper', 'printed',
                                  'taxicab, obstacle polarity, max first, c_max 5'])
@pytest.mark.parametrize('n', [8, 12])
def test_maps_read_as_words_match_the_reference(name, n):
    """
    Check fit on maps of a multiple of 8 cells, whose bit rows come from 8-byte words.

    The compiled fit reads such maps (frame = map) as words (art._map_bits); 10 x 10 maps
    above take the cell-by-cell path. Dense maps (inverted), an empty one and a duplicate
    are in the set.
    """
    X = random_structures(seed=n, P=40, n=n)
    fast, _ = compare(CONFIGS[name], X, random_structures(seed=n + 1, P=12, n=n))
    assert 1 < fast.n_classes


@pytest.mark.skipif(not TRAINING.exists(), reason='config/scenarios/training.yaml not generated')
@pytest.mark.parametrize('name', ['paper', 'registered', 'recognizer defaults'])
def test_generated_structures_match_the_reference(name):
    X = training_views()
    compare(CONFIGS[name], X[:30], X[30:])


def test_the_comparison_notices_a_changed_equation():
    """
    Check that the comparison notices a changed equation.

    Sanity: the same comparison fails when the reference's vigilance or learning rate is
    perturbed, so agreement above is not vacuous.
    """
    X = random_structures(3)
    fast = ShadowedART(rho=0.5, beta=0.3)
    labels = list(fast.fit(X))
    for changed in ({'rho': 0.6, 'beta': 0.3}, {'rho': 0.5, 'beta': 0.31}):
        ref = Reference(**changed)
        other = ref.fit(X)
        assert other != labels or not np.allclose(
            fast.weights, np.array(ref.W), rtol=0, atol=1e-12) or len(ref.W) != fast.n_classes
    ref = Reference(rho=0.5, beta=0.3)
    assert ref.fit(X) == labels                      # and unperturbed it agrees


@pytest.mark.parametrize('name', list(CONFIGS))
def test_compiled_structure_and_shadow_equal_the_public_ones_and_the_reference(name):
    """
    Check the compiled structure and shadow against the public ones.

    The one-pass compiled X* (what fit, learn and classify use) is bit-identical to
    structure() + shadow() and to the reference's brute-force distances.
    """
    X = random_structures(5, P=25, n=9)
    net, ref = ShadowedART(**CONFIGS[name]), Reference(**CONFIGS[name])
    S, Xs = net._structure_and_shadow(X.astype(bool))
    np.testing.assert_array_equal(S, net.structure(X))
    np.testing.assert_array_equal(Xs, net.shadow(X).reshape(len(X), -1))
    np.testing.assert_array_equal(Xs, np.array([ref.shadow(ref.structure(x)) for x in X]))


def _twin_state():
    """Return samples and a fitted state whose neurons come in identical pairs (W0, W0, W1...)."""
    X = random_structures(11, P=30, n=12)
    net = ShadowedART(rho=0.5, beta=0.3)
    net.fit(X)
    state = net.to_state()
    state['weights'] = np.repeat(state['weights'], 2, axis=0)
    state['counts'] = np.repeat(state['counts'], 2)
    state['n_classes'] *= 2
    return X, state


def test_equal_choices_go_to_the_lower_neuron():
    """
    Check exact ties of T between neurons against the reference.

    A state whose neurons come in identical pairs: every sample's T ties between the two of
    a pair, and the lower index must win (eq. 9, ties to the lower k), in classify and in
    learn mode (learning then moves the first of a pair away from its twin).
    """
    X, state = _twin_state()
    twin, ref = ShadowedART.from_state(state), Reference(rho=0.5, beta=0.3)
    ref.W = [w.copy() for w in state['weights']]
    classes = [twin.classify(x).class_id for x in X]
    assert classes == [ref.classify(x) for x in X]
    assert all(k >= 0 and k % 2 == 0 for k in classes)              # the first of a pair
    assert [twin.learn(x).class_id for x in X] == [ref.learn(x) for x in X]
    np.testing.assert_allclose(twin.weights, np.array(ref.W), rtol=0, atol=1e-12)


def test_decisions_on_rho_itself_follow_the_sequential_sums():
    """
    Check T >= rho decided on the sequential sums when rho is exactly a sample's T.

    The kernel scores T first with reassociated sums, which may differ from the sequential
    ones in the last bits. With rho set to the sequential T of each probe against a one-class
    network, the probe must resonate (and report exactly that T); with rho one step above,
    it must not.
    """
    X = random_structures(21, P=40, n=12)
    ref = Reference(rho=0.01, c_max=1)
    base = ShadowedART(rho=0.01, c_max=1)
    base.learn(X[1])
    ref.learn(X[1])
    state = base.to_state()
    checked = 0
    for x in X[2:]:
        t = ref.choice(ref.shadow(ref.structure(x)))[0]
        if not 0.0 < t < 1.0:
            continue
        for rho, resonates in ((t, True), (float(np.nextafter(t, 2.0)), False)):
            state['params']['rho'] = rho
            rec = ShadowedART.from_state(state).classify(x)
            assert (rec.class_id == 0) == resonates, (t, rho)
            if resonates:
                assert rec.choice == t                    # the sequential sums' T, bit for bit
        checked += 1
    assert checked >= 20


def test_a_neuron_scored_first_changes_no_label():
    """
    Check that a neuron scored first (fit's step 8 hints) keeps the reference's winner.

    The twin state of test_equal_choices_go_to_the_lower_neuron, with the second of each pair
    (or a random neuron) scored first: every T ties within a pair, and the lower index must
    still win, in classify and in learn mode; weights stay those of the reference.
    """
    X, state = _twin_state()
    rng = np.random.default_rng(4)
    for learn in (False, True):
        for how in ('twin', 'random'):
            twin, ref = ShadowedART.from_state(state), Reference(rho=0.5, beta=0.3)
            ref.W = [w.copy() for w in state['weights']]
            Xs = twin._prepare(X)
            want = [ref.present(x, learn) for x in Xs]
            if how == 'twin':                    # the second of the pair the reference picks
                hints = np.array([k + 1 if k >= 0 and k % 2 == 0 else -1 for k in want])
            else:
                hints = rng.integers(-1, twin.n_classes, size=len(X))
            got = twin._present(Xs, learn, hints=hints)[0]
            assert list(got) == want, (learn, how)
            np.testing.assert_allclose(twin.weights, np.array(ref.W), rtol=0, atol=1e-12)
            if not learn:
                assert all(k >= 0 and k % 2 == 0 for k in got)   # the first of a pair


def test_frames_wider_than_64_columns_match_the_reference():
    """
    Check frames wider than 64 columns (the ring_levels path) against the reference.

    33 x 33 maps registered into a 65 x 65 frame: X*, its spans and masses come from the
    distance-transform path instead of the bit rows.
    """
    X = random_structures(7, P=10, n=33)
    kw = {'registration': 'centroid', 'rho': 0.4, 'beta': 0.3}
    net = ShadowedART(**kw)
    net.input_shape = (33, 33)
    _, Xs, _, _, spans, mass = net._structure_and_shadow(X.astype(bool), True, True)
    assert net.frame_shape() == (65, 65)
    for x, (a, b), s in zip(Xs, spans, mass):
        nz = np.flatnonzero(x)
        assert (a, b) == ((nz[0], nz[-1] + 1) if nz.size else (0, 0))
        assert s == pytest.approx(x.sum(), rel=1e-12)
    fast, _ = compare(kw, X, X[:3])
    assert 1 < fast.n_classes


def test_a_second_fit_forgets_the_first_and_matches_the_reference():
    """
    Fit after learning other maps: the old classes are gone (fit allocates after CCS).

    The second fit must equal the reference's fresh fit (labels, weights), and a later
    learn must still grow the network past the room the fit reserved.
    """
    X, other = random_structures(5), random_structures(6, P=30)
    net = ShadowedART(rho=0.6, beta=0.2)
    net.fit(other)
    for x in other[:5]:
        net.learn(x)
    assert net.n_classes > 0
    ref = Reference(rho=0.6, beta=0.2)
    assert list(net.fit(X)) == ref.fit(X)
    np.testing.assert_allclose(net.weights, np.array(ref.W), rtol=0, atol=1e-12)
    assert int(net.counts.sum()) == len(net.centres_) + len(X)   # steps 7 and 8 only
    probe = random_structures(7, P=90)                # enough new classes to outgrow the room
    for x in probe:
        assert net.learn(x).class_id == ref.learn(x)
    np.testing.assert_allclose(net.weights, np.array(ref.W), rtol=0, atol=1e-12)


@pytest.mark.parametrize('name', list(CONFIGS))
def test_an_empty_networks_first_sample_learned_in_numpy_is_the_kernels(name):
    """
    Check the first sample of an empty network, learned without the compiled kernels.

    ShadowedART.learn on an empty network (what a fresh recognizer's first classify
    does before numba's kernels are loaded) gives the Recognition, weights, counts and
    state of the compiled path (learn_many) and of the reference, for empty, sparse and
    dense first maps; learning goes on with the same labels and weights after it.
    """
    from artplan_ros.core.art import _ARTBase

    kw = CONFIGS[name]
    X = random_structures(21, P=16, n=9)
    for first in (0, 1, 2, 3, 8):                       # empty, sparse, dense (inverted)
        seq = np.concatenate([X[first:first + 1], X])
        numpy_net, kernel_net, once = ShadowedART(**kw), ShadowedART(**kw), ShadowedART(**kw)
        ref = Reference(**kw)
        rec = numpy_net.learn(seq[0])
        assert rec == _ARTBase._one(once, seq[0], True)    # the compiled path's Recognition
        assert (rec.class_id, rec.new_class, rec.n_classes, rec.choice) == (0, True, 1, 1.0)
        assert list(kernel_net.learn_many(seq[:1])) == [0] == [ref.learn(seq[0])]
        a, b = numpy_net.to_state(), kernel_net.to_state()
        np.testing.assert_array_equal(a.pop('weights'), b.pop('weights'))
        np.testing.assert_array_equal(a.pop('counts'), b.pop('counts'))
        assert a == b
        np.testing.assert_array_equal(numpy_net.weights, np.array(ref.W))
        labels = [numpy_net.learn(x).class_id for x in seq[1:]]
        assert labels == list(kernel_net.learn_many(seq[1:])) == [ref.learn(x) for x in seq[1:]]
        np.testing.assert_array_equal(numpy_net.weights, kernel_net.weights)
        np.testing.assert_allclose(numpy_net.weights, np.array(ref.W), rtol=0, atol=1e-12)


def test_an_empty_networks_first_sample_refuses_what_the_compiled_path_refuses():
    for bad in (np.full((5, 5), 2, dtype=np.uint8), np.full((5, 5), 0.5), np.zeros(5)):
        for net in (ShadowedART(), ShadowedART(shadow_metric='euclidean')):
            with pytest.raises(ValueError) as err:
                net.learn(bad)
            with pytest.raises(ValueError) as compiled:
                ShadowedART().learn_many(bad[None])
            assert str(err.value) == str(compiled.value) and net.n_classes == 0


@pytest.mark.parametrize('name', ['paper', 'printed'])
def test_ties_in_ccs_go_to_the_lexicographically_first_map(name):
    """
    Check CCS's ties (eq. 3's least density, eq. 5's least S_p) against the reference.

    Single-obstacle maps all share the least density, and maps that are mirror images
    of each other tie in S_p: the centres (their order too), labels and weights must be
    the reference's, which breaks every tie by the lexicographic order of the maps.
    """
    rng = np.random.default_rng(8)
    X = np.zeros((30, 9, 9), dtype=np.uint8)
    for k, (r, c) in enumerate([(1, 1), (1, 7), (7, 1), (7, 7), (4, 4), (0, 4), (8, 4)]):
        X[k, r, c] = 1
    for x in X[7:19]:
        r, c = rng.integers(0, 7, size=2)
        x[r:r + 2, c:c + rng.integers(1, 3)] = 1
    X[19:30] = X[7:18, :, ::-1]                     # mirror images: equal S_p in pairs
    fast, ref = compare(CONFIGS[name], X, X[:4])
    assert len(fast.centres_) > 7
