# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The shadowed hidden layer X -> X* (sec. 3.2.2, step 4)."""

from artplan_ros.core.shadow import shadow_transform
import numpy as np
import pytest


def one_cell(n=9):
    x = np.zeros((n, n), dtype=np.uint8)
    x[n // 2, n // 2] = 1
    return x


def test_levels_fall_with_distance():
    xs = shadow_transform(one_cell(), depth=2, decay=0.5)
    c = 4
    assert xs[c, c] == 1.0
    assert xs[c, c + 1] == 0.5 and xs[c + 1, c + 1] == 0.5      # chessboard ring 1
    assert xs[c, c + 2] == 0.25 and xs[c - 2, c - 2] == 0.25   # ring 2
    assert xs[c, c + 3] == 0.0                                 # beyond the depth
    assert xs.dtype == np.float64 and xs.min() >= 0 and xs.max() <= 1


@pytest.mark.parametrize('depth,decay', [(2, 0.5), (3, 0.7), (4, 0.6)])
def test_depth_and_decay_parameters(depth, decay):
    xs = shadow_transform(one_cell(11), depth=depth, decay=decay)
    row = xs[5, 5:]
    expected = [decay ** d if d <= depth else 0.0 for d in range(6)]
    np.testing.assert_allclose(row, expected)
    assert np.all(np.diff(row) <= 0)


def test_depth_zero_is_identity_and_empty_map_has_no_shadow():
    x = one_cell()
    np.testing.assert_array_equal(shadow_transform(x, depth=0), x.astype(float))
    assert not shadow_transform(np.zeros((5, 5))).any()


def test_batch_equals_each_map_and_metrics():
    rng = np.random.default_rng(0)
    X = (rng.random((6, 12, 12)) < 0.05).astype(np.uint8)
    X[0] = 0
    batch = shadow_transform(X, 3, 0.6)
    for x, xs in zip(X, batch):
        np.testing.assert_array_equal(shadow_transform(x, 3, 0.6), xs)
    tx = shadow_transform(one_cell(), 2, 0.5, metric='taxicab')
    assert tx[5, 5] == 0.25 and tx[4, 5] == 0.5 and tx[6, 6] == 0.0
    eu = shadow_transform(one_cell(), 2, 0.5, metric='euclidean')
    assert eu[4, 5] == 0.5 and 0.25 < eu[5, 5] < 0.5


@pytest.mark.parametrize('kw', [{'depth': -1}, {'depth': 1.5}, {'decay': 0.0}, {'decay': 1.0},
                                {'metric': 'cosine'}])
def test_bad_parameters(kw):
    with pytest.raises(ValueError):
        shadow_transform(one_cell(), **kw)


def test_bad_shape():
    with pytest.raises(ValueError):
        shadow_transform(np.zeros(5))


def _reference(x, depth, decay, metric):
    """One scipy distance transform per map, as the first implementation did."""
    from scipy import ndimage
    out = np.zeros(x.shape, dtype=np.float64)
    for p, ob in enumerate(x.astype(bool)):
        if not ob.any():
            continue
        d = ndimage.distance_transform_cdt(~ob, metric=metric).astype(np.float64)
        near = d <= depth
        out[p][near] = np.power(decay, d[near])
    return out


@pytest.mark.parametrize('metric', ['chessboard', 'taxicab'])
@pytest.mark.parametrize('depth', [1, 3, 6])
def test_stack_transform_equals_per_map_distance_transform(metric, depth):
    """
    Check the stack dilation against scipy's distance transform.

    The whole-stack dilation gives bit for bit scipy's per-map distance transform,
    with obstacles on the border, empty and full maps, and planes that never mix.
    """
    rng = np.random.default_rng(depth)
    X = (rng.random((40, 13, 9)) < 0.04).astype(np.uint8)
    X[0] = 0
    X[1] = 1
    X[2, 0, :] = 1
    X[3, :, -1] = 1
    np.testing.assert_array_equal(shadow_transform(X, depth, 0.6, metric),
                                  _reference(X, depth, 0.6, metric))


@pytest.mark.parametrize('metric', ['chessboard', 'taxicab'])
def test_dilated_levels_in_numpy_are_the_compiled_ring_levels(metric):
    """shadow.dilated_levels (an empty network's first sample) gives ring_levels' integers."""
    from artplan_ros.core.shadow import dilated_levels, ring_levels

    rng = np.random.default_rng(7)
    chess = metric == 'chessboard'
    for shape in ((13, 9), (1, 7), (6, 1), (5, 70), (19, 19)):
        for depth in (0, 1, 2, 4, 7):
            for density in (0.0, 0.03, 0.2, 1.0):
                ob = rng.random(shape) < density
                want = np.empty(shape, dtype=np.int64)
                ring_levels(ob, depth, chess, want)
                got = dilated_levels(ob, depth, chess)
                assert got.dtype == np.int64
                np.testing.assert_array_equal(got, want)
    ob = np.zeros((9, 9), dtype=bool)
    ob[4, 4] = True
    levels = dilated_levels(ob, 3, chess)
    assert levels[1, 1] == (3 if chess else 4) and levels[4, 1] == 3 and levels[0, 0] == 4
