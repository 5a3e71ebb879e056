# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The paper's Figures 6, 7 and 8: knowledge level k and output neurons N per sample.

One PNG per phase, k on the left axis and N on a second y-axis on the right, the
way the paper draws them. Over several seeds each curve is the mean across the
seeds with a band of mean +/- sd (plot_phase_spread). Figures are drawn without
pyplot (Agg, no display needed). Figure 8 is the first test set's (the default random set, or
the first --test FILE).
"""

from __future__ import annotations

from pathlib import Path
import sys
from typing import Sequence

FIGURES = (
    ('fig6_organized.png', 'train-organized',
     'Figure 6: k and N, training with the organised sequence of samples'),
    ('fig7_random.png', 'train-random',
     'Figure 7: k and N, training with the random sequence of samples'),
    ('fig8_experienced.png', 'test',
     'Figure 8: k and N, experienced robot on the random examples'),
)


def _figure():
    """
    Return a figure and its axes, without pyplot.

    A bare Figure saves PNGs through Agg and needs no display; pyplot's import (backends,
    state) cost every experiment 0.4 s.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 4.5), dpi=100)
    return fig, fig.subplots()


def _max_n_locator():
    from matplotlib.ticker import MaxNLocator

    return MaxNLocator(integer=True)


def preload() -> None:
    """Import what drawing needs (matplotlib, its Figure and Agg: 0.3-0.4 s) ahead of a figure."""
    from .code_cache import code_key

    drawing_inputs()
    code_key()                  # once here, not in every drawer forked after this
    from matplotlib.backends import backend_agg  # noqa: F401
    from matplotlib.figure import Figure  # noqa: F401


#: rc settings that do not change a saved figure (the backend's is resolved only by pyplot)
_RC_NOT_DRAWN = ('backend', 'interactive', 'keymap.', 'toolbar', 'webagg.', 'savefig.directory',
                 'timezone')


def drawing_inputs() -> str:
    """
    Return the text _drawing_inputs gives, without importing matplotlib when it is not loaded.

    matplotlib's settings in a process that has not loaded it are those its files give,
    so the text is kept (code_cache.cached) per _rc_sources(): the installs and every
    file matplotlib reads its settings from. A kept figure is then found without
    matplotlib's import (0.3-0.4 s of CPU); once loaded, the settings are read as they
    stand (a program may have changed them).
    """
    if 'matplotlib' in sys.modules:
        return _drawing_inputs()
    from .code_cache import cached

    return cached('drawing-inputs', _drawing_inputs, _rc_sources())


#: the environment variables matplotlib's settings file is found by (matplotlib_fname)
_RC_VARIABLES = ('MATPLOTLIBRC', 'MPLCONFIGDIR', 'XDG_CONFIG_HOME', 'HOME')


def _rc_sources() -> str:
    """
    Return a text naming what matplotlib's and Pillow's settings are read from, as it is now.

    matplotlib's and Pillow's installs (their __init__'s path, size and time), the
    defaults file in mpl-data, and every place matplotlib_fname() looks for a user's
    matplotlibrc (the working directory's, $MATPLOTLIBRC, $MPLCONFIGDIR, the XDG or home
    configuration folder), each file's size and time; only the standard library.
    """
    import importlib.util
    import os

    from .code_cache import file_text, installed

    env = {v: os.environ.get(v) for v in _RC_VARIABLES}
    home = os.path.expanduser('~')
    places = ['matplotlibrc', os.path.join(home, '.config', 'matplotlib', 'matplotlibrc'),
              os.path.join(home, '.matplotlib', 'matplotlibrc')]
    if env['MATPLOTLIBRC']:
        places += [env['MATPLOTLIBRC'], os.path.join(env['MATPLOTLIBRC'], 'matplotlibrc')]
    if env['MPLCONFIGDIR']:
        places.append(os.path.join(env['MPLCONFIGDIR'], 'matplotlibrc'))
    if env['XDG_CONFIG_HOME']:
        places.append(os.path.join(env['XDG_CONFIG_HOME'], 'matplotlib', 'matplotlibrc'))
    spec = importlib.util.find_spec('matplotlib')
    if spec is not None and spec.origin:
        places.append(os.path.join(os.path.dirname(spec.origin), 'mpl-data', 'matplotlibrc'))
    return repr((sys.platform, env, installed('matplotlib'), installed('PIL'),
                 [file_text(p) for p in places]))


def _drawing_inputs() -> str:
    """
    Return a text naming everything but the data that a figure's PNG bytes depend on.

    matplotlib's and Pillow's versions and every rc setting that is drawn (a user's
    matplotlibrc included); plots.py itself is in code_cache's key.
    """
    import matplotlib
    import PIL

    rc = sorted((k, v) for k, v in dict.items(matplotlib.rcParams)
                if not k.startswith(_RC_NOT_DRAWN))
    return repr((matplotlib.__version__, matplotlib.__file__, PIL.__version__, rc))


def plot_phase(episodes: Sequence[dict], path: str | Path, title: str) -> Path:
    """Draw k (line, left axis) and N (steps, right axis) against the sample number."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(phase_png(episodes, title))
    return path


def phase_png(episodes: Sequence, title: str, frame: PhaseFigure | None = None) -> bytes:
    """
    Return plot_phase's figure as PNG bytes (drawn ahead, written when the run succeeded).

    The bytes are a function of the points drawn, the title and matplotlib's code and
    settings, so they are kept per version of them (code_cache.cached_bytes): a repeated
    experiment (the same seed) writes the same figures without drawing them (0.45 s of
    matplotlib for three). `frame`: the figure's PhaseFigure built ahead (same title).
    """
    from .code_cache import cached_bytes

    x, k, n, new, inputs = _points(episodes, title)
    return cached_bytes(_slug(title), lambda: _draw_phase(x, k, n, new, title, frame),
                        inputs, check=_whole_png)


def kept_png(episodes: Sequence, title: str) -> bytes | None:
    """Return phase_png's bytes when they are kept (None: they must be drawn); no matplotlib."""
    from .code_cache import kept_bytes

    return kept_bytes(_slug(title), _points(episodes, title)[-1], check=_whole_png)


def png_file(episodes: Sequence, title: str) -> Path | None:
    """Return the file phase_png keeps these points' figure in (None: no cache here)."""
    from .code_cache import bytes_file

    return bytes_file(_slug(title), _points(episodes, title)[-1])


def figures_kept(run: str) -> bool:
    """
    Return True when the figures of `run` were drawn before and are kept (a guess; no matplotlib).

    `run`: a text naming what an experiment's figures depend on besides the code (the
    CLI's arguments and input files). The figure helper (figure_worker) then does not load
    matplotlib ahead; each figure is still looked up by its own points (kept_png), and one
    found missing is drawn.
    """
    from .code_cache import table

    files = table('figure-runs').get(_run_id(run))
    return bool(files) and all(Path(f).is_file() for f in files)


def remember_figures(run: str, rows: dict[str, Sequence]) -> None:
    """Note the kept files of `run`'s figures ({phase: its episodes}) for figures_kept."""
    from .code_cache import add_to_table

    files = [png_file(rows[phase], title) for _, phase, title in FIGURES]
    if all(f is not None and f.is_file() for f in files):
        add_to_table('figure-runs', {_run_id(run): [str(f) for f in files]})


def _run_id(run: str) -> str:
    import hashlib

    return hashlib.sha256(run.encode()).hexdigest()[:24]


def _points(episodes: Sequence, title: str) -> tuple[list, list, list, list, str]:
    """Return a figure's points (sample, k, N, new class) and the text its bytes are kept by."""
    import json

    eps = [e if isinstance(e, dict) else e.to_dict() for e in episodes]
    x = [int(e['index']) + 1 for e in eps]
    k = [float(e['knowledge_level']) for e in eps]
    n = [int(e['n_classes']) for e in eps]
    new = [bool(e['new_class']) for e in eps]
    return x, k, n, new, json.dumps([title, x, k, n, new]) + drawing_inputs()


def _slug(title: str) -> str:
    """Return a file-name part for a figure's title (its first words)."""
    return ''.join(c if c.isalnum() else '-' for c in title.split(':')[0]).lower()


def _whole_png(data: bytes) -> bool:
    """Return True for the bytes of a whole PNG (its signature and its IEND chunk)."""
    return data.startswith(b'\x89PNG\r\n\x1a\n') and data.endswith(b'IEND\xaeB`\x82')


def _draw_phase(x: list[int], k: list[float], n: list[int], new_class: list[bool],
                title: str, frame: PhaseFigure | None = None) -> bytes:
    """Draw phase_png's figure: k (line, left axis) and N (steps, right axis) per sample."""
    return (frame if frame is not None else PhaseFigure(title)).png(x, k, n, new_class)


#: tick marks (with their labels and grid lines) each axis of a PhaseFigure makes ahead:
#: more than MaxNLocator's and AutoLocator's at most 11 (a draw uses as many as it needs)
_TICKS_AHEAD = 12


class PhaseFigure:
    """
    phase_png's figure in two steps: its frame now, its points when the phase is done.

    The frame (figure, both axes, labels, grid, title, empty k and N lines, the axes'
    tick marks) needs no data: the figure helper (figure_worker) builds it while the
    experiment starts, so a phase's end costs only its points, limits, legend, layout and
    the PNG. The PNG is the one the figure drawn in one go gives (the limits are set
    explicitly, so lines that get their points later are drawn the same). One use.
    """

    def __init__(self, title: str):
        self.fig, self.ax_k = _figure()
        ax_k = self.ax_k
        self.k_line, = ax_k.plot([], [], color='tab:blue', marker='.', markersize=4,
                                 linewidth=1.4, label='knowledge level k')
        ax_k.set_xlabel('sample')
        ax_k.xaxis.set_major_locator(_max_n_locator())
        ax_k.set_ylabel('knowledge level k', color='tab:blue')
        ax_k.tick_params(axis='y', labelcolor='tab:blue')
        ax_k.grid(True, alpha=0.3)
        self.ax_n = ax_n = ax_k.twinx()
        self.n_line, = ax_n.step([], [], where='post', color='tab:red', linewidth=1.4,
                                 label='output neurons N')
        ax_n.set_ylabel('number of output neurons N', color='tab:red')
        ax_n.tick_params(axis='y', labelcolor='tab:red')
        ax_k.set_title(title, fontsize=10)
        for axis in (ax_k.xaxis, ax_k.yaxis, ax_n.yaxis):   # made as the draw needs them
            axis.get_major_ticks(_TICKS_AHEAD)

    def retitle(self, title: str) -> PhaseFigure:
        """
        Give the frame another title (before its points); returns it.

        The title's text is the only part of a frame that differs between figures, so one
        frame built ahead serves any of them (the drawers forked from the figure helper).
        """
        self.ax_k.set_title(title, fontsize=10)
        return self

    def png(self, x: list[int], k: list[float], n: list[int], new_class: list[bool]) -> bytes:
        """Return the PNG bytes of the figure with these points (sample, k, N, new class)."""
        import io

        ax_k, ax_n = self.ax_k, self.ax_n
        self.k_line.set_data(x, k)
        self.n_line.set_data(x, n)
        new = [(xi, ni) for xi, ni, flag in zip(x, n, new_class) if flag]
        if new:
            ax_n.plot(*zip(*new), linestyle='none', marker='^', color='tab:red', markersize=5,
                      label='new class')
        if k:   # one scale on both axes: k ~ N when every class is solved as well as on average
            top = max(max(k), max(n), 1.0) * 1.15
            ax_k.set_ylim(0, top)
            ax_n.set_ylim(0, top)
        if x:
            ax_k.set_xlim(0.5, max(x) + 0.5)
        lines = ax_k.get_legend_handles_labels()
        lines2 = ax_n.get_legend_handles_labels()
        ax_k.legend(lines[0] + lines2[0], lines[1] + lines2[1], loc='lower right', fontsize=8)
        self._lay_out()
        out = io.BytesIO()
        self.fig.savefig(out, format='png')
        return out.getvalue()

    def _lay_out(self) -> None:
        """
        Set fig.tight_layout()'s subplot parameters, kept per the texts they depend on.

        Tight layout measures the texts around the axes (tick labels, their offsets, the
        axis labels, the title; the legend and the clipped lines lie inside the axes) by
        drawing them, 40 % of a figure's PNG. The same texts in a figure of the same size
        under the same settings (_drawing_inputs) give the same parameters, so they are kept
        (code_cache.cached, by those texts as the figure holds them before its layout) and a
        later figure with the same texts gets them set directly: the same PNG bytes. The
        layout engine is run, not left on the figure (savefig would lay it out again).
        """
        import json

        from matplotlib.layout_engine import TightLayoutEngine

        from .code_cache import cached

        fig = self.fig
        texts: list = [fig.get_size_inches().tolist(), fig.dpi, self.ax_k.get_title()]
        for axis in (self.ax_k.xaxis, self.ax_k.yaxis, self.ax_n.yaxis):
            fmt = axis.get_major_formatter()
            texts.append([fmt.format_ticks(axis.get_majorticklocs()), fmt.get_offset(),
                          axis.get_label_text()])

        def tight() -> list[float]:
            TightLayoutEngine().execute(fig)
            sp = fig.subplotpars
            return [sp.left, sp.right, sp.bottom, sp.top, sp.wspace, sp.hspace]

        left, right, bottom, top, wspace, hspace = cached(
            'layout-' + _slug(self.ax_k.get_title()), tight, json.dumps(texts) + drawing_inputs())
        fig.subplots_adjust(left=left, right=right, bottom=bottom, top=top, wspace=wspace,
                            hspace=hspace)


def _finish(fig, ax_k, ax_n, top: float, n_samples: int, title: str, path) -> Path:
    ax_k.set_ylim(0, top)
    ax_n.set_ylim(0, top)
    if n_samples:
        ax_k.set_xlim(0.5, n_samples + 0.5)
    lines = ax_k.get_legend_handles_labels()
    lines2 = ax_n.get_legend_handles_labels()
    ax_k.legend(lines[0] + lines2[0], lines[1] + lines2[1], loc='lower right', fontsize=8)
    ax_k.set_title(title, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format='png')
    return path


def plot_phase_spread(runs: Sequence[Sequence[dict]], path: str | Path, title: str) -> Path:
    """
    K and N against the sample number over several seeds: mean line, mean +/- sd band.

    `runs`: one episode list per seed, the same phase; samples beyond the
    shortest run are left out (every seed runs the same scenarios, so none are).
    """
    import numpy as np

    n = min(len(r) for r in runs)
    k = np.array([[float(e['knowledge_level']) for e in r[:n]] for r in runs])
    c = np.array([[int(e['n_classes']) for e in r[:n]] for r in runs], dtype=float)
    x = np.arange(1, n + 1)
    ddof = 1 if len(runs) > 1 else 0
    fig, ax_k = _figure()
    k_mean, k_sd = k.mean(axis=0), k.std(axis=0, ddof=ddof)
    ax_k.fill_between(x, k_mean - k_sd, k_mean + k_sd, color='tab:blue', alpha=0.25,
                      linewidth=0, label='k, mean ± sd')
    ax_k.plot(x, k_mean, color='tab:blue', linewidth=1.6, label=f'k, mean of {len(runs)} seeds')
    ax_k.set_xlabel('sample')
    ax_k.xaxis.set_major_locator(_max_n_locator())
    ax_k.set_ylabel('knowledge level k', color='tab:blue')
    ax_k.tick_params(axis='y', labelcolor='tab:blue')
    ax_k.grid(True, alpha=0.3)
    ax_n = ax_k.twinx()
    c_mean, c_sd = c.mean(axis=0), c.std(axis=0, ddof=ddof)
    ax_n.fill_between(x, c_mean - c_sd, c_mean + c_sd, step='post', color='tab:red', alpha=0.2,
                      linewidth=0, label='N, mean ± sd')
    ax_n.step(x, c_mean, where='post', color='tab:red', linewidth=1.6,
              label='output neurons N, mean')
    ax_n.set_ylabel('number of output neurons N', color='tab:red')
    ax_n.tick_params(axis='y', labelcolor='tab:red')
    top = max(float((k_mean + k_sd).max()) if n else 0.0,
              float((c_mean + c_sd).max()) if n else 0.0, 1.0) * 1.15
    return _finish(fig, ax_k, ax_n, top, n, title, path)


def _figure_episodes(eps: list[dict], phase: str) -> list[dict]:
    """Return a figure's episodes: the phase's, for `test` only the first test set's."""
    sel = [e for e in eps if e['phase'] == phase]
    if phase == 'test' and sel and sel[0].get('test_set') is not None:
        sel = [e for e in sel if e.get('test_set') == sel[0]['test_set']]
    return sel


def plot_experiment(episodes: Sequence, out_dir: str | Path) -> list[Path]:
    """
    Return the three figures of an experiment's results (phases missing are skipped).

    Episodes of several seeds (their `seed`) give the spread figures.
    """
    eps = [e if isinstance(e, dict) else e.to_dict() for e in episodes]
    seeds = list(dict.fromkeys(e.get('seed') for e in eps))
    paths = []
    for name, phase, title in FIGURES:
        if len(seeds) > 1:
            runs = [_figure_episodes([e for e in eps if e.get('seed') == s], phase) for s in seeds]
            runs = [r for r in runs if r]
            if runs:
                paths.append(plot_phase_spread(runs, Path(out_dir) / name,
                                               f'{title} ({len(runs)} seeds)'))
            continue
        sel = _figure_episodes(eps, phase)
        if sel:
            paths.append(plot_phase(sel, Path(out_dir) / name, title))
    return paths
