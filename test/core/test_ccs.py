# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Cluster-centre seeking, eqs. 3-5."""

from artplan_ros.core.ccs import density, relative_similarity, seek_cluster_centres
from artplan_ros.core.shadow import shadow_transform
import numpy as np
import pytest


def sample_set(seed=0, P=30, n=10):
    rng = np.random.default_rng(seed)
    X = np.zeros((P, n, n), dtype=np.uint8)
    for x in X:
        r, c = rng.integers(0, n - 3, 2)
        x[r:r + rng.integers(1, 3), c:c + rng.integers(1, 6)] = 1
    return X


def test_density_is_eq3():
    X = sample_set()
    np.testing.assert_array_equal(density(X), X.reshape(len(X), -1).sum(1))


def test_relative_similarity_is_eq4():
    X = sample_set()
    Xs = shadow_transform(X)
    Y = Xs[[0, 3, 5]]
    s = relative_similarity(Xs, Y)
    for p in range(len(X)):
        brute = sum((Xs[p] * y).sum() for y in Y) / (len(Y) * Xs[p].sum())
        assert s[p] == pytest.approx(brute)


def test_first_centre_min_or_max_density_then_min_similarity():
    X = sample_set()
    Xs = shadow_transform(X)
    c = seek_cluster_centres(X, Xs, 5)
    assert density(X)[c[0]] == density(X).min()
    cm = seek_cluster_centres(X, Xs, 5, first='max')
    assert density(X)[cm[0]] == density(X).max()
    # eq. 5: the second centre has the minimum S_p against the first
    s = relative_similarity(Xs, Xs[c[:1]])
    s[c[0]] = np.inf
    assert s[c[1]] == pytest.approx(s.min())
    assert len(c) == 5 and len(set(c.tolist())) == 5


def test_centres_do_not_depend_on_order():
    X = sample_set(seed=3, P=40)
    Xs = shadow_transform(X)
    ref = X[seek_cluster_centres(X, Xs, 12)]
    for seed in range(5):
        o = np.random.default_rng(seed).permutation(len(X))
        got = X[o][seek_cluster_centres(X[o], Xs[o], 12)]
        np.testing.assert_array_equal(got, ref)


def test_stops_at_cmax_or_when_no_sample_remains_and_skips_duplicates():
    X = sample_set(P=6)
    X = np.concatenate([X, X])                     # every matrix twice
    Xs = shadow_transform(X)
    c = seek_cluster_centres(X, Xs, 100)
    assert len(c) == len(np.unique(X.reshape(len(X), -1), axis=0))
    assert len(seek_cluster_centres(X, Xs, 2)) == 2
    with pytest.raises(ValueError):
        seek_cluster_centres(X, Xs, 0)
    with pytest.raises(ValueError):
        seek_cluster_centres(X, Xs, 3, first='median')


def _brute_centres(X, Xs, c_max, first='min'):
    """Eqs. 3-5 from scratch at every step: S_p against all centres, then the pick."""
    from artplan_ros.core.ccs import _pick, canonical_rank
    rank, group = canonical_rank(X)
    centres = [_pick(density(X), rank, first)]
    while len(centres) < min(c_max, len(X)):
        s = relative_similarity(Xs, Xs[centres])
        free = ~np.isin(group, group[centres])
        if not free.any():
            break
        s[~free] = np.nan
        centres.append(_pick(s, rank, 'min'))
    return np.asarray(centres)


@pytest.mark.parametrize('sparse', [False, True])
def test_incremental_centres_equal_the_brute_force_both_paths(sparse, monkeypatch):
    """The incremental dot products (dense or sparse path) pick the brute-force centres."""
    import artplan_ros.core.ccs as ccs
    monkeypatch.setattr(ccs, '_DENSE_BYTES', -1 if sparse else 1 << 40)
    for seed in range(3):
        X = sample_set(seed=seed, P=60, n=12)
        Xs = shadow_transform(X, 3, 0.6)
        for first in ('min', 'max'):
            np.testing.assert_array_equal(seek_cluster_centres(X, Xs, 40, first),
                                          _brute_centres(X, Xs, 40, first))


@pytest.mark.parametrize('fill', ['sparse rows', 'dense rows'])
def test_long_rows_pick_the_brute_force_centres(fill):
    """
    Check _seek on rows of >= 1024 cells (its float32 copy of their non-zero cells).

    32 x 32 maps: with few obstacles X* is sparse (the compressed non-zero cells are summed);
    with many (above the fill limit) the compression stops part way and the dense float32
    rows are used. Both pick the brute-force centres, duplicates and an empty map included.
    """
    import artplan_ros.core.ccs as ccs
    rng = np.random.default_rng(7)
    X = np.zeros((36, 32, 32), dtype=np.uint8)
    for x in X[1:]:
        for _ in range(rng.integers(1, 3) if fill == 'sparse rows' else 12):
            r, c = rng.integers(0, 28, 2)
            x[r:r + rng.integers(1, 5), c:c + rng.integers(1, 9)] = 1
    X[5] = X[9]
    Xs = shadow_transform(X, 3, 0.6)
    nz = np.count_nonzero(Xs) / Xs.size
    assert (nz < ccs._SPARSE_FILL) == (fill == 'sparse rows')
    for first in ('min', 'max'):
        np.testing.assert_array_equal(seek_cluster_centres(X, Xs, 30, first),
                                      _brute_centres(X, Xs, 30, first))


@pytest.mark.parametrize('shape', [(3, 5), (9, 9), (8, 8), (1, 1), (20, 20)])
def test_canonical_rank_is_the_lexicographic_order(shape):
    """
    Check the rank (the ties' order) and groups against sorted tuples of the cells.

    Cell counts below, at and above whole bytes and 64-cell words; identical matrices share
    a group and keep their input order.
    """
    from artplan_ros.core.ccs import canonical_rank
    rng = np.random.default_rng(sum(shape))
    X = rng.random((60,) + shape) < 0.3
    X[5] = X[7]
    X[9] = X[40]
    rank, group = canonical_rank(X)
    keys = [tuple(int(v) for v in x.ravel()) for x in X]
    want = sorted(range(len(X)), key=lambda i: (keys[i], i))
    assert list(np.argsort(rank)) == want
    for i in range(len(X)):
        for j in range(len(X)):
            assert (group[i] == group[j]) == (keys[i] == keys[j])


@pytest.mark.parametrize('shape', [(0, 9, 9), (0, 0, 4), (3, 0, 4)])
def test_canonical_rank_of_empty_batches_and_empty_matrices(shape):
    """No matrices give empty ranks; empty matrices are all identical, in input order."""
    from artplan_ros.core.ccs import canonical_rank
    rank, group = canonical_rank(np.zeros(shape, dtype=bool))
    assert list(rank) == list(range(shape[0])) and list(group) == [0] * shape[0]


@pytest.mark.parametrize('fill', [0.3, 0.03])
@pytest.mark.parametrize('shape', [(3, 5), (9, 9), (1, 1), (20, 20), (4, 64), (7, 63)])
def test_rank_of_bit_rows_is_canonical_rank(shape, fill):
    """
    Check the compiled fit's ranks (from bit rows) against canonical_rank's and sorted cells.

    Random matrices with duplicates, several empty ones and rows that differ only in their
    last column (the bit 63 of a 64-column row), and (rows left) a third of them sharing
    their first non-zero row, so the integer heads tie and the whole rows decide: the same
    rank and group for every matrix.
    """
    from artplan_ros.core.ccs import canonical_rank, rank_of_bit_rows
    rng = np.random.default_rng(sum(shape) + 1)
    X = rng.random((70,) + shape) < fill
    if shape[0] > 1:
        X[40:64, 0] = False
        X[40:64, 1] = X[41, 1] | (np.arange(shape[1]) == shape[1] - 1)
    X[5] = X[7]
    X[9] = X[40]
    X[11] = X[12] = X[30] = False
    X[13] = X[14]
    X[13, 0, -1] = not X[14, 0, -1]
    weights = np.left_shift(np.uint64(1), np.arange(shape[1], dtype=np.uint64))
    bits = (X.astype(np.uint64) * weights).sum(axis=2, dtype=np.uint64)
    want_rank, want_group = canonical_rank(X)
    for width in (shape[1], 64):                 # integer heads when they fit, else merge sort
        rank, group = rank_of_bit_rows(bits, width)
        np.testing.assert_array_equal(rank, want_rank)
        np.testing.assert_array_equal(group, want_group)
    keys = [tuple(int(v) for v in x.ravel()) for x in X]
    assert list(np.argsort(rank)) == sorted(range(len(X)), key=lambda i: (keys[i], i))
    for P in (0, 1):
        r, g = rank_of_bit_rows(bits[:P])
        assert list(r) == list(range(P)) and list(g) == [0] * P
