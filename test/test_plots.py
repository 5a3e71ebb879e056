# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""PhaseFigure's kept layout gives the PNG bytes of the tight layout it stands for."""

from __future__ import annotations

from artplan_ros import plots


def _tight_png(title, *rows):
    """Draw the figure as before the layout was kept: tight layout run on each figure."""
    from matplotlib.layout_engine import TightLayoutEngine

    fig = plots.PhaseFigure(title)
    fig._lay_out = lambda: TightLayoutEngine().execute(fig.fig)
    return fig.png(*rows)


def _rows(n_samples, n_max):
    x = list(range(1, n_samples + 1))
    n = [1 + i * n_max // n_samples for i in range(n_samples)]
    k = [0.9 * v for v in n]
    new = [i == 0 or n[i] != n[i - 1] for i in range(n_samples)]
    return x, k, n, new


def test_a_kept_layout_draws_the_tight_layouts_png():
    """
    Check figures whose texts differ (one- and two-digit ticks) against the tight layout.

    Each is drawn twice (its layout measured, then kept) under one title, one after the
    other: a layout kept for the wrong texts (the first figure's for the second) would
    move the axes and change the bytes.
    """
    title = 'Figure 9: test figure'
    small, large = _rows(20, 7), _rows(300, 40)
    for rows in (small, large, small):
        want = _tight_png(title, *rows)
        assert plots.PhaseFigure(title).png(*rows) == want
        assert plots.PhaseFigure(title).png(*rows) == want
    assert _tight_png(title, *small) != _tight_png(title, *large)
