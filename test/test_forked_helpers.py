# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The in-process experiment's forked helpers, kept figures and collector-free start-up.

train-organized in a forked copy (InprocessEngine.fork_phases) gives the episodes and
knowledge files of the sequential run; its errors are raised in the caller; a figure
kept by code_cache is the figure drawn again, a changed point or a file cut short draws
it again; a figure helper that fails says why and is reaped.
"""

from __future__ import annotations

import json
from pathlib import Path
import subprocess
import sys

from artplan_ros import plots
from artplan_ros.code_cache import _path
from artplan_ros.experiment import InprocessEngine, run_experiment

PHASES = ('train-organized', 'train-random', 'test')


def _run(out: Path, fork: bool) -> tuple[list[dict], list[str]]:
    """Run the default protocol (seed 5) in process; (episodes, progress bars in order)."""
    bars: list[str] = []

    def factory(name, total):
        bars.append(name)
        return None, lambda: None

    output = run_experiment(InprocessEngine(fork_phases=fork), seed=5, out_dir=out,
                            progress_factory=factory)
    return [e.to_dict() for e in output.episodes], bars


#: a process of its own: pytest runs a thread, and nothing forks beside a thread
_FORKED = """
import json, sys
from pathlib import Path
sys.path.insert(0, sys.argv[2])
from test_forked_helpers import _run
try:
    episodes, bars = _run(Path(sys.argv[1]), True)
except Exception as exc:
    episodes, bars = type(exc).__name__ + ': ' + str(exc), []
import multiprocessing
left = len(multiprocessing.active_children())
print(json.dumps({'episodes': episodes, 'bars': bars, 'left': left}))
"""


def _forked(out: Path) -> dict:
    p = subprocess.run([sys.executable, '-c', _FORKED, str(out), str(Path(__file__).parent)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.splitlines()[-1])


def test_a_forked_train_organized_gives_the_episodes_and_files_of_one_process(tmp_path):
    forked = _forked(tmp_path / 'forked')
    alone, bars_alone = _run(tmp_path / 'alone', False)
    assert bars_alone == list(PHASES)
    assert forked['bars'] == ['train-random', 'test', 'train-organized']   # it ran elsewhere
    assert forked['left'] == 0
    assert [e['phase'] for e in forked['episodes']] == [e['phase'] for e in alone]
    assert forked['episodes'] == json.loads(json.dumps(alone))
    for name in ('organized.json', 'random.json', 'experienced.json'):
        assert ((tmp_path / 'forked' / 'knowledge' / name).read_bytes()
                == (tmp_path / 'alone' / 'knowledge' / name).read_bytes()), name


def test_an_error_of_the_forked_phase_is_raised_here_and_nothing_is_left(tmp_path):
    out = tmp_path / 'out'
    (out / 'knowledge' / 'organized.json').mkdir(parents=True)     # cannot be saved there
    forked = _forked(out)
    assert forked['episodes'].startswith('KnowledgeNotSaved: ')
    assert 'organized.json' in forked['episodes']
    assert (out / 'knowledge' / 'random.json').is_file()           # the rest ran in the caller
    assert forked['left'] == 0


ROWS = [{'index': i, 'knowledge_level': 0.3 * i, 'n_classes': 1 + i // 3,
         'new_class': i % 3 == 0} for i in range(9)]
TITLE = 'Figure 9: a test figure'


def _fresh(rows, title=TITLE) -> bytes:
    return plots._draw_phase([r['index'] + 1 for r in rows],
                             [r['knowledge_level'] for r in rows],
                             [r['n_classes'] for r in rows],
                             [r['new_class'] for r in rows], title)


def _kept_file(rows, title=TITLE) -> Path:
    inputs = json.dumps([title, [r['index'] + 1 for r in rows],
                         [float(r['knowledge_level']) for r in rows],
                         [int(r['n_classes']) for r in rows],
                         [bool(r['new_class']) for r in rows]]) + plots._drawing_inputs()
    return _path(plots._slug(title), inputs, '.bin')


def test_a_kept_figure_is_the_figure_drawn_again():
    first = plots.phase_png(ROWS, TITLE)
    kept = _kept_file(ROWS)
    assert kept.read_bytes() == first                              # kept by the first call
    assert plots.phase_png(ROWS, TITLE) == first == _fresh(ROWS)


def test_a_changed_point_or_a_file_cut_short_draws_the_figure_again():
    plots.phase_png(ROWS, TITLE)
    changed = [dict(r) for r in ROWS]
    changed[4]['knowledge_level'] += 0.5
    png = plots.phase_png(changed, TITLE)
    assert png != plots.phase_png(ROWS, TITLE)
    assert png == _fresh(changed)
    kept = _kept_file(ROWS)
    kept.write_bytes(kept.read_bytes()[:1000])                     # a write cut short
    assert plots.phase_png(ROWS, TITLE) == _fresh(ROWS)
    assert kept.read_bytes() == _fresh(ROWS)


def _drawn_in_one_go(rows, title=TITLE) -> bytes:
    """Draw the figure straight from its points (plots.py before PhaseFigure): the reference."""
    import io

    x = [r['index'] + 1 for r in rows]
    k = [r['knowledge_level'] for r in rows]
    n = [r['n_classes'] for r in rows]
    fig, ax_k = plots._figure()
    ax_k.plot(x, k, color='tab:blue', marker='.', markersize=4, linewidth=1.4,
              label='knowledge level k')
    ax_k.set_xlabel('sample')
    ax_k.xaxis.set_major_locator(plots._max_n_locator())
    ax_k.set_ylabel('knowledge level k', color='tab:blue')
    ax_k.tick_params(axis='y', labelcolor='tab:blue')
    ax_k.grid(True, alpha=0.3)
    ax_n = ax_k.twinx()
    ax_n.step(x, n, where='post', color='tab:red', linewidth=1.4, label='output neurons N')
    ax_n.set_ylabel('number of output neurons N', color='tab:red')
    ax_n.tick_params(axis='y', labelcolor='tab:red')
    new = [(xi, r['n_classes']) for xi, r in zip(x, rows) if r['new_class']]
    if new:
        ax_n.plot(*zip(*new), linestyle='none', marker='^', color='tab:red', markersize=5,
                  label='new class')
    if k:
        top = max(max(k), max(n), 1.0) * 1.15
        ax_k.set_ylim(0, top)
        ax_n.set_ylim(0, top)
    if x:
        ax_k.set_xlim(0.5, max(x) + 0.5)
    lines = ax_k.get_legend_handles_labels()
    lines2 = ax_n.get_legend_handles_labels()
    ax_k.legend(lines[0] + lines2[0], lines[1] + lines2[1], loc='lower right', fontsize=8)
    ax_k.set_title(title, fontsize=10)
    fig.tight_layout()
    out = io.BytesIO()
    fig.savefig(out, format='png')
    return out.getvalue()


def test_a_figure_on_a_frame_built_ahead_is_the_figure_drawn_in_one_go():
    """
    plots.PhaseFigure (the drawers' frame, built before the points) gives the same PNG.

    So does a frame built for another title and retitled (the helper's one template).
    """
    no_new = [{**r, 'new_class': False} for r in ROWS]
    many = [{'index': i, 'knowledge_level': 40 * (1 - 0.97 ** i), 'n_classes': 2 + i // 4,
             'new_class': i % 4 == 0} for i in range(134)]
    for rows in (ROWS, no_new, many, ROWS[:1], []):
        frame = plots.PhaseFigure(TITLE)                # ahead: before the points exist
        ahead = frame.png([r['index'] + 1 for r in rows], [r['knowledge_level'] for r in rows],
                          [r['n_classes'] for r in rows], [r['new_class'] for r in rows])
        assert ahead == _fresh(rows) == _drawn_in_one_go(rows), len(rows)
        other = plots.PhaseFigure('Figure 6: the frame of another figure').retitle(TITLE)
        assert other.png([r['index'] + 1 for r in rows], [r['knowledge_level'] for r in rows],
                         [r['n_classes'] for r in rows],
                         [r['new_class'] for r in rows]) == ahead, len(rows)
    assert _fresh(ROWS) != _drawn_in_one_go(ROWS, 'Figure 9: another title')


_FAILING_HELPER = """
import json
from artplan_ros.figure_worker import FigureWorker
worker = FigureWorker.start()
assert worker is not None, 'no fork in a one-thread process'
worker.phase_done('train-organized', [{'index': 0, 'knowledge_level': 'not a number',
                                       'n_classes': 1, 'new_class': True}])
drawn = worker.result()
print(json.dumps({'drawn': drawn, 'error': worker.error, 'alive': worker.process.is_alive(),
                  'exit': worker.process.exitcode}))
"""


def test_a_figure_helper_that_fails_says_why_and_is_reaped():
    p = subprocess.run([sys.executable, '-c', _FAILING_HELPER], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    got = json.loads(p.stdout.splitlines()[-1])
    assert got['drawn'] is None
    assert 'ValueError' in got['error']
    assert got['alive'] is False and got['exit'] == 0


def test_the_program_runs_its_start_up_without_the_collector_and_turns_it_back_on(
        tmp_path, monkeypatch):
    """cli.main() as the program: the collector off until the work begins, on after it."""
    import gc

    from artplan_ros import cli
    from artplan_ros.core.generator import generate_smoke_set
    from artplan_ros.core.scenarios import dump_scenarios

    scen = tmp_path / 'smoke.yaml'
    scen.write_text(dump_scenarios(generate_smoke_set()[:2]), encoding='utf-8')
    seen: list[bool] = []
    factory = cli._progress_factory

    def watching(enabled: bool = True):
        inner = factory(False)

        def wrapped(phase, total):
            seen.append(gc.isenabled())             # before the start-up ends
            update, close = inner(phase, total)
            seen.append(gc.isenabled())             # the work's own garbage: collected
            return update, close
        return wrapped

    monkeypatch.setattr(cli, '_progress_factory', watching)
    monkeypatch.setattr(sys, 'argv', ['artplan', 'run', '--engine', 'inprocess', '--scenarios',
                                      str(scen), '--out', str(tmp_path / 'out')])
    frozen = gc.get_freeze_count()
    try:
        assert cli.main() == 0
        assert seen == [False, True]
        assert gc.isenabled() and gc.get_freeze_count() > frozen
    finally:
        gc.enable()
        gc.unfreeze()


_SETTINGS = """
import json, sys
from artplan_ros import plots
text = plots.drawing_inputs()
loaded = 'matplotlib' in sys.modules
print(json.dumps({'loaded': loaded, 'same': text == plots._drawing_inputs()}))
"""


def _settings(env=None) -> dict:
    import os

    p = subprocess.run([sys.executable, '-c', _SETTINGS], capture_output=True, text=True,
                       timeout=300, env={**os.environ, **(env or {})})
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.splitlines()[-1])


def test_the_drawing_settings_kept_are_matplotlibs_and_follow_a_users_matplotlibrc(tmp_path):
    """
    drawing_inputs() without matplotlib is the text matplotlib's settings give.

    The second process finds it kept (no import); a matplotlibrc named by $MATPLOTLIBRC
    right after must not get the kept text of the defaults (it would not equal the
    settings matplotlib then reads).
    """
    _settings()
    assert _settings() == {'loaded': False, 'same': True}
    rc = tmp_path / 'matplotlibrc'
    rc.write_text('lines.linewidth: 3.5\n', encoding='utf-8')
    assert _settings({'MATPLOTLIBRC': str(rc)})['same']
    assert _settings({'MATPLOTLIBRC': str(rc)}) == {'loaded': False, 'same': True}
    rc.write_text('lines.linewidth: 2.5\n', encoding='utf-8')        # edited: read again
    assert _settings({'MATPLOTLIBRC': str(rc)})['same']
    assert _settings()['same']


_KEPT_HELPER = """
import json, sys
from pathlib import Path
from artplan_ros import plots
from artplan_ros.figure_worker import FigureWorker
run, out, rows = sys.argv[1], Path(sys.argv[2]), json.loads(sys.argv[3])
real = plots.preload


def preload():                      # the forked helper inherits it: did it load matplotlib?
    (out / 'loaded').write_text('matplotlib')
    real()


plots.preload = preload
worker = FigureWorker.start(run=lambda: run)
assert worker is not None, 'no fork in a one-thread process'
for phase in ('train-organized', 'train-random', 'test'):
    worker.phase_done(phase, rows[phase])
drawn = worker.result()
for name, png in (drawn or {}).items():
    (out / name).write_bytes(png)
print(json.dumps({'names': list(drawn or {}), 'error': worker.error,
                  'loaded': (out / 'loaded').exists()}))
"""


def _helper_figures(run: str, rows: dict, out: Path) -> dict:
    out.mkdir(parents=True)
    p = subprocess.run([sys.executable, '-c', _KEPT_HELPER, run, str(out), json.dumps(rows)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    got = json.loads(p.stdout.splitlines()[-1])
    assert got['error'] is None
    assert got['names'] == [name for name, _, _ in plots.FIGURES]
    return got


def test_a_run_whose_figures_are_kept_needs_no_matplotlib_and_a_wrong_guess_draws_them(
        tmp_path):
    """
    The figure helper skips matplotlib for a run it saw drawn; its figures are still right.

    First run: drawn (matplotlib loaded), then remembered; the same run again: the kept
    PNGs without loading matplotlib; the same run text with other points (the guess
    wrong): matplotlib loaded and each figure drawn from its own points.
    """
    import uuid

    run = f'test run {uuid.uuid4()}'
    rows = {phase: [{**r, 'knowledge_level': r['knowledge_level'] + j} for r in ROWS]
            for j, (_, phase, _) in enumerate(plots.FIGURES)}
    changed = {phase: [{**r, 'n_classes': r['n_classes'] + 1} for r in got]
               for phase, got in rows.items()}
    assert not plots.figures_kept(run)
    for case, points, loaded in (('first', rows, True), ('again', rows, False),
                                 ('wrong guess', changed, True)):
        got = _helper_figures(run, points, tmp_path / case)
        assert got['loaded'] is loaded, case
        for name, phase, title in plots.FIGURES:
            assert (tmp_path / case / name).read_bytes() == _fresh(points[phase], title), case
    assert plots.figures_kept(run)
    plots.png_file(changed['test'], plots.FIGURES[2][2]).unlink()
    assert not plots.figures_kept(run)
