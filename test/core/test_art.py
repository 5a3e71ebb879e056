# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""ShadowedART, FuzzyART, ART1: choice, vigilance, learning rules, working mode, save/load."""

import json

from artplan_ros.core.art import ART1, complement_code, FuzzyART, register_centroid, ShadowedART
from artplan_ros.core.types import Recognition
import numpy as np
import pytest


def bar(r, c0, c1, n=12):
    x = np.zeros((n, n), dtype=np.uint8)
    x[r, c0:c1] = 1
    return x


def test_choice_function_is_eqs_6_to_8_over_all_neurons():
    net = ShadowedART(rho=0.99, c_max=1)
    maps = [bar(2, 1, 6), bar(6, 3, 10), bar(9, 0, 4)]
    for x in maps:
        assert net.learn(x).new_class
    q = bar(3, 2, 7)
    xs = net.shadow(q).ravel()
    W = net.weights
    T = np.minimum(xs, W).sum(1) / np.maximum(xs, W).sum(1)       # eqs. 6-8, numpy reference
    rec = net.classify(q)
    assert rec.choice == pytest.approx(T.max())
    low = ShadowedART(rho=0.0)
    low.learn_many(np.array(maps))
    assert low.classify(q).class_id == int(np.argmax(T))          # eq. 9: best match


def test_vigilance_new_neuron_and_classify_does_not_learn():
    net = ShadowedART(rho=0.6)
    r0 = net.learn(bar(2, 1, 6))
    assert isinstance(r0, Recognition) and r0.new_class and r0.class_id == 0 and r0.choice == 1.0
    before = net.to_state()
    far = bar(10, 6, 11)
    c = net.classify(far)
    assert c.class_id == -1 and not c.learned and not c.new_class and net.n_classes == 1
    np.testing.assert_array_equal(net.to_state()['weights'], before['weights'])
    r1 = net.learn(far)                                           # working mode creates a class
    assert r1.new_class and r1.class_id == 1 and r1.n_classes == 2
    r2 = net.learn(bar(2, 1, 6))
    assert r2.class_id == 0 and not r2.new_class and net.counts.tolist() == [2, 1]


def _one_class_net(update, w_value, beta=0.1):
    """
    Return a 1-class network whose weight is w_value everywhere.

    A 1-class network whose weight is w_value everywhere (rho 0: always resonates;
    shadow decay 0.5, so a cell next to an obstacle has x* = 0.5).
    """
    net = ShadowedART(rho=0.0, beta=beta, update=update, shadow_decay=0.5)   # level 1 = 0.5
    net.learn(bar(5, 4, 8, n=9))
    st = net.to_state()
    st['weights'] = np.full_like(st['weights'], w_value)
    return ShadowedART.from_state(st)


def test_printed_eqs_11_13_move_away_where_the_text_reading_moves_toward():
    """x* = 0.5 (a cell next to an obstacle), w = 0.6: eq. 11 gives 0.9 * 0.1 = 0.09."""
    x = np.zeros((9, 9), dtype=np.uint8)
    x[4, 4] = 1
    cell = (4, 5)                                                  # shadow level 1: x* = 0.5
    printed = _one_class_net('printed', 0.6)
    text = _one_class_net('text', 0.6)
    assert printed.shadow(x)[cell] == 0.5
    printed.learn(x)
    text.learn(x)
    wp = printed.weights.reshape(9, 9)[cell]
    wt = text.weights.reshape(9, 9)[cell]
    print(f'x*=0.5 w=0.6 beta=0.1: printed eq.11 -> {wp:.4f}, text -> {wt:.4f}')
    assert wp == pytest.approx((1 - 0.1) * (0.6 - 0.5))           # eq. 11 literally
    assert wt == pytest.approx(0.6 + 0.1 * (0.5 - 0.6))
    assert abs(wt - 0.5) < abs(0.6 - 0.5) < abs(wp - 0.5)          # text toward, printed away
    # eq. 12 overshoots above 1 too: x* = 1, w = 0.05 -> 1.1 * 0.95
    p2 = _one_class_net('printed', 0.05)
    p2.learn(x)
    assert p2.weights.reshape(9, 9)[4, 4] == pytest.approx(1.1 * 0.95)


def test_text_update_always_moves_toward_the_input():
    rng = np.random.default_rng(1)
    for _ in range(20):
        w0 = rng.random()
        net = _one_class_net('text', w0, beta=float(rng.uniform(0.05, 0.9)))
        x = (rng.random((9, 9)) < 0.1).astype(np.uint8)
        xs = net.shadow(x).ravel()
        net.learn(x)
        w1 = net.weights.ravel()
        assert np.all(np.abs(w1 - xs) <= np.abs(w0 - xs) + 1e-15)


def test_eq13_and_eq14_printed():
    x = np.zeros((9, 9), dtype=np.uint8)
    x[4, 4] = 1
    net = _one_class_net('printed', 0.0)
    net.learn(x)
    w = net.weights.reshape(9, 9)
    assert w[4, 4] == pytest.approx(0.1) and w[4, 5] == pytest.approx(0.05) and w[0, 0] == 0.0


def test_weights_grow_by_doubling_and_keep_old_classes():
    net = ShadowedART(rho=0.999)
    maps = np.array([bar(r, c, c + 2, n=20) for r in range(0, 20, 4) for c in range(0, 18, 3)])
    labels = net.learn_many(maps)
    assert net.n_classes == len(maps) == len(set(labels.tolist())) and net._W.shape[0] >= len(maps)
    np.testing.assert_array_equal(net.classify_many(maps), labels)


def test_fit_presents_centres_first_and_returns_final_pass_labels():
    X = np.array([bar(r, 1, 8) for r in range(1, 11)] + [bar(5, 0, 11)])
    net = ShadowedART(rho=0.3, c_max=3)
    labels = net.fit(X)
    assert len(net.centres_) == 3 and labels.shape == (len(X),)
    assert net.counts.sum() == len(X) + 3  # centres learned, then all samples
    with pytest.raises(ValueError):
        net.learn(np.zeros((5, 5)))                               # wrong shape
    with pytest.raises(ValueError):
        net.learn(np.full((12, 12), 2))                           # not binary


def test_density_polarity_option():
    x = bar(5, 2, 9)
    inv = 1 - x
    net = ShadowedART()
    np.testing.assert_array_equal(net.shadow(x), net.shadow(inv))
    lit = ShadowedART(polarity='obstacle')
    assert lit.shadow(inv).mean() > 0.8


@pytest.mark.parametrize('cls,make', [
    (ShadowedART, lambda: np.array([bar(r, 1, 7) for r in range(0, 12, 3)])),
    (FuzzyART, lambda: complement_code(np.array([bar(r, 1, 7) for r in range(0, 12, 3)]))),
    (ART1, lambda: np.array([bar(r, 1, 7) for r in range(0, 12, 3)])),
])
def test_state_round_trip(cls, make):
    X = make()
    net = cls(rho=0.5) if cls is not ART1 else cls(rho=0.5, L=2.0)
    net.learn_many(X)
    st = net.to_state()
    plain = {k: v for k, v in st.items() if not isinstance(v, np.ndarray)}
    json.dumps(plain)
    assert st['version'] == 1 and st['network'] == cls.__name__
    back = cls.from_state(st)
    assert back.n_classes == net.n_classes
    np.testing.assert_array_equal(back.classify_many(X), net.classify_many(X))
    np.testing.assert_array_equal(back.learn_many(X), net.learn_many(X))
    np.testing.assert_array_equal(back.weights, net.weights)


@pytest.mark.parametrize('change,word', [
    (lambda s: s.update(version=99), 'version'),
    (lambda s: s.pop('weights'), 'weights'),
    (lambda s: s.update(network='FuzzyART'), 'FuzzyART'),
    (lambda s: s.update(weights=s['weights'][:, :5]), 'shape'),
    (lambda s: s.update(weights=s['weights'] + 5), '[0, 1'),
    (lambda s: s.update(weights=s['weights'].astype(str)), 'numeric'),
    (lambda s: s.update(counts=s['counts'].astype(float)), 'integers'),
    (lambda s: s.update(counts=s['counts'][:1]), 'counts'),
    (lambda s: s['params'].update(rho=3.0), 'rho'),
    (lambda s: s.update(input_shape=[3, 3]), 'input_shape'),
    (lambda s: s.update(n_classes=-1), 'n_classes'),
])
def test_from_state_rejects_bad_states(change, word):
    net = ShadowedART(rho=0.9)
    net.learn_many(np.array([bar(1, 1, 5), bar(8, 4, 11)]))
    st = net.to_state()
    st['params'] = dict(st['params'])
    change(st)
    with pytest.raises(ValueError, match=None) as err:
        ShadowedART.from_state(st)
    assert word in str(err.value)


def test_art1_fast_learning():
    a = np.array([1, 1, 1, 0, 0, 0], dtype=np.uint8)
    b = np.array([1, 1, 0, 0, 0, 0], dtype=np.uint8)
    c = np.array([0, 0, 0, 1, 1, 1], dtype=np.uint8)
    net = ART1(rho=0.6, L=2.0)
    labels = net.learn_many(np.array([a, b, c]))
    assert labels.tolist() == [0, 0, 1]
    np.testing.assert_array_equal(net.weights[0], a & b)          # w <- I ^ w


def test_fuzzy_art_rejects_unprepared_input():
    net = FuzzyART(0.5, 0.001, 1.0)
    with pytest.raises(ValueError):
        net.learn(np.ones(7))
    with pytest.raises(ValueError):
        net.fit(np.ones((3, 8)))
    with pytest.raises(ValueError):
        FuzzyART(rho=1.5, alpha=0.001, beta=1.0)


def _reference_shadowed(net, X, learn=True):
    """Step 9-13 in plain numpy, scoring every neuron (no pruning): labels, weights."""
    Xs = net.shadow(X).reshape(len(X), -1)
    W = []
    labels = []
    for x in Xs:
        if W:
            A = np.asarray(W)
            T = np.minimum(x, A).sum(1) / np.maximum(x, A).sum(1)
            k = int(np.argmax(T))
            if T[k] >= net.rho:
                labels.append(k)
                if learn:
                    W[k] = W[k] + net.beta * (x - W[k])
                continue
        labels.append(len(W) if learn else -1)
        if learn:
            W.append(x.copy())
    return np.asarray(labels), np.asarray(W)


@pytest.mark.parametrize('registration', ['none', 'centroid'])
@pytest.mark.parametrize('rho', [0.3, 0.5, 0.8])
def test_pruned_kernel_equals_scoring_every_neuron(rho, registration):
    """
    Check the pruned kernel against scoring every neuron.

    The kernel's bounds skip neurons; its labels and weights are those of the full scan,
    on sparse maps where most neurons are skipped and on dense ones where few are.
    """
    rng = np.random.default_rng(int(rho * 10))
    for density in (0.03, 0.3):
        X = (rng.random((150, 16, 16)) < density).astype(np.uint8)

        def make():
            return ShadowedART(rho=rho, beta=0.2, polarity='obstacle', registration=registration)
        net = make()
        got = net.learn_many(X)
        ref, W = _reference_shadowed(make(), X)
        np.testing.assert_array_equal(got, ref)
        np.testing.assert_allclose(net.weights, W, rtol=0, atol=1e-12)
        # classify: the reported best T when nothing resonates is the full scan's too
        Q = (rng.random((40, 16, 16)) < density).astype(np.uint8)
        Qs = net.shadow(Q).reshape(len(Q), -1)
        A = net.weights
        T = (np.minimum(Qs[:, None], A).sum(2) / np.maximum(Qs[:, None], A).sum(2)).max(1)
        recs = [net.classify(q) for q in Q]
        np.testing.assert_allclose([r.choice for r in recs], T, rtol=1e-12, atol=0)
        assert [r.class_id >= 0 for r in recs] == list(T >= rho)


def _blob(rng, n=12, m=14):
    x = np.zeros((n, m), dtype=np.uint8)
    x[3:9, 4:10] = rng.random((6, 6)) < 0.4
    return x


def test_centroid_registration_makes_a_translated_structure_identical():
    """
    Check that registration makes a translated structure identical.

    Unclipped translations by up to 3 cells give bit-identical registered maps; nothing is
    lost, and the rounded centroid lands on the frame's centre.
    """
    rng = np.random.default_rng(3)
    for _ in range(20):
        x = _blob(rng)
        if not x.any():
            continue
        ref = register_centroid(x[None])[0]
        assert ref.shape == (23, 27) and ref.sum() == x.sum()
        r, c = np.nonzero(ref)
        assert np.floor(r.mean() + 0.5) == 11 and np.floor(c.mean() + 0.5) == 13
        for dr, dc in [(-3, 0), (2, 3), (0, -3), (3, -2), (1, 1)]:
            moved = np.roll(x, (dr, dc), axis=(0, 1))        # the blob lies inside: nothing wraps
            np.testing.assert_array_equal(register_centroid(moved[None])[0], ref)


def test_centroid_rounds_half_up_and_empty_maps_stay_empty():
    x = np.zeros((2, 4, 4), dtype=bool)
    x[0, 1, 1] = x[0, 2, 1] = True                           # row centroid 1.5 -> 2
    out = register_centroid(x)
    assert out.shape == (2, 7, 7) and not out[1].any()
    assert np.argwhere(out[0]).tolist() == [[2, 3], [3, 3]]  # rows 1, 2 moved by 3 - 2 = +1


def test_registered_network_recognises_a_shifted_structure_exactly():
    rng = np.random.default_rng(5)
    x = _blob(rng)
    plain, reg = ShadowedART(rho=0.9), ShadowedART(rho=0.9, registration='centroid')
    plain.learn(x)
    reg.learn(x)
    moved = np.roll(x, (2, -2), axis=(0, 1))
    assert plain.classify(moved).class_id == -1               # the paper's reading: too far
    rec = reg.classify(moved)
    assert rec.class_id == 0 and rec.choice == 1.0
    assert reg.weights.shape == (1, 23 * 27)


def test_registered_state_round_trip_and_older_states():
    rng = np.random.default_rng(6)
    X = np.array([_blob(rng) for _ in range(8)])
    net = ShadowedART(rho=0.6, registration='centroid')
    net.learn_many(X)
    st = net.to_state()
    assert st['params']['registration'] == 'centroid' and st['dim'] == 23 * 27
    back = ShadowedART.from_state(st)
    assert back.registration == 'centroid'
    np.testing.assert_array_equal(back.classify_many(X), net.classify_many(X))
    # a state saved before the parameter existed was made without registration
    old = ShadowedART(rho=0.6)
    old.learn_many(X)
    ost = old.to_state()
    ost['params'] = {k: v for k, v in ost['params'].items() if k != 'registration'}
    assert ShadowedART.from_state(ost).registration == 'none'
    # a registered state whose frame does not fit its input shape is refused, naming it
    st['params'] = dict(st['params'], registration='none')
    with pytest.raises(ValueError, match='registration'):
        ShadowedART.from_state(st)
    with pytest.raises(ValueError, match='registration'):
        ShadowedART(registration='pca')


@pytest.mark.parametrize('metric', ['chessboard', 'taxicab', 'euclidean'])
def test_uint8_maps_with_other_values_are_refused_and_nothing_learned_is_lost(metric):
    """
    Check uint8 maps holding a 2: one clear error from fit, learn and classify.

    For uint8 the shadow pass checks the values (no separate reduction); the error comes
    before anything is changed, so the classes learned before stay as they were.
    """
    X = np.array([bar(r, 1, 8) for r in range(1, 11)], dtype=np.uint8)
    net = ShadowedART(rho=0.3, c_max=3, shadow_metric=metric)
    net.fit(X)
    before = net.to_state()
    bad = X.copy()
    bad[4, 3, 3] = 2
    for call in (net.fit, lambda b: net.learn(b[4]), lambda b: net.classify(b[4])):
        with pytest.raises(ValueError, match='0 and 1'):
            call(bad)
        after = net.to_state()
        np.testing.assert_array_equal(after['weights'], before['weights'])
        assert after['n_classes'] == before['n_classes']
        np.testing.assert_array_equal(after['counts'], before['counts'])
