# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The in-process experiment's figures, drawn by a forked helper on the second core.

The in-process experiment runs its episodes in a few tenths of a second; importing
matplotlib and drawing the three figures took about as long again on the same core.
`FigureWorker.start()` forks a helper before the run: the helper imports the plotting
module while this process starts its phases, draws each figure (or finds it drawn:
plots.phase_png) as soon as its phase is done (`phase_done`; each in a drawer forked
from the helper, so figures whose phases end together are drawn side by side) and hands
back the PNG bytes (`result`), the bytes plot_experiment writes for the same episodes.
A run whose figures it saw drawn before (`run`, plots.figures_kept) is answered from the
kept PNGs without loading matplotlib. It forks only where that is safe (POSIX,
one Python thread, `second_core()`: two cores this process may use). A helper that fails
says why (`error`, printed by the CLI) and leaves the drawing to the caller (`result` is
None); it never outlives the caller: it exits at the end of its input, which the
caller's exit closes. Only the standard library is imported here.
"""

from __future__ import annotations

import os
import signal
import sys
import threading

#: the episode fields plots.phase_png reads (the rest stays in this process)
_FIELDS = ('index', 'knowledge_level', 'n_classes', 'new_class')


def _drawer(conn, title: str, inherited, template=None) -> None:
    """
    One figure's drawer (forked by the helper): its frame now, then rows -> ('ok', PNG).

    Its frame: `template` (the helper's plots.PhaseFigure, built once matplotlib is
    loaded) retitled, else built here; waits for its phase's rows and answers ('ok', PNG)
    or ('error', text); None or the end of its input (the helper gone) ends it without
    drawing.
    """
    for other in inherited:                         # the helper's ends: its exit is our EOF
        other.close()
    try:
        from artplan_ros.plots import phase_png, PhaseFigure
        frame = template.retitle(title) if template is not None else PhaseFigure(title)
        failed = None
    except Exception as exc:  # noqa: BLE001 - reported when the rows come
        frame, failed = None, f'{type(exc).__name__}: {exc}'
    try:
        rows = conn.recv()
    except (EOFError, OSError):
        rows = None
    if rows is None:
        conn.close()
        return
    try:
        if failed is not None:
            raise RuntimeError(failed)
        answer = ('ok', phase_png(rows, title, frame))
    except Exception as exc:  # noqa: BLE001 - sent to the caller, which draws and reports it
        answer = ('error', f'{type(exc).__name__}: {exc}')
    try:
        conn.send(answer)
    except OSError:
        pass                                        # the helper is gone
    finally:
        conn.close()


def _start_drawers(ctx, figures, helper_ends,
                   template=None) -> tuple[dict[str, tuple], str | None]:
    """
    Fork one drawer per figure ({phase: (process, connection, file name)}, error or None).

    Forked before any phase is done, each with `template` (one frame for all: 0.03-0.05 s
    of CPU each built its own); the figures of phases that end together are then drawn
    side by side on the free cores.
    """
    drawers: dict[str, tuple] = {}
    mine: list = list(helper_ends)                  # closed in each drawer
    for name, phase, title in figures:
        here, there = ctx.Pipe()
        drawer = ctx.Process(target=_drawer, args=(there, title, [*mine, here], template),
                             name=f'figure {name}', daemon=True)
        try:
            drawer.start()
        except OSError as exc:
            here.close()
            return drawers, f'cannot start a drawer: {exc}'
        finally:
            there.close()
        mine.append(here)
        drawers[phase] = (drawer, here, name)
    return drawers, None


def _serve(inp, out, parent_ends, run=None) -> None:
    """
    Draw (phase, rows) requests until (None, None); reply {file name: PNG} or an error text.

    Each figure is drawn by its own drawer, forked from this helper once matplotlib is
    loaded (_start_drawers), so the figures of phases that end together are drawn side by
    side on the free cores. When `run()` names a run whose figures are kept
    (plots.figures_kept), matplotlib is not loaded: each phase's figure is read from the
    cache (plots.kept_png), and only a figure found missing loads it and the drawers.
    """
    import multiprocessing

    signal.signal(signal.SIGINT, signal.SIG_IGN)    # the caller's Ctrl-C: an end of input here
    for conn in parent_ends:                        # so the caller's exit is an end of input
        conn.close()
    ctx = multiprocessing.get_context('fork')
    drawers: dict[str, tuple] = {}
    figures: tuple = ()
    error = None
    try:
        from artplan_ros import plots
        figures = plots.FIGURES
    except Exception as exc:  # noqa: BLE001 - sent to the caller, which draws and reports it
        error = f'{type(exc).__name__}: {exc}'
    try:
        run_key = run() if run is not None and error is None else None
        kept_mode = run_key is not None and plots.figures_kept(run_key)
    except Exception:  # noqa: BLE001 - only a guess: without it every figure is drawn
        run_key, kept_mode = None, False

    def start_drawing():
        nonlocal drawers, error
        try:
            plots.preload()                     # while the caller starts its phases
            template = plots.PhaseFigure(figures[0][2])     # each drawer's frame, retitled
            drawers, error = _start_drawers(ctx, figures, (inp, out), template)
        except Exception as exc:  # noqa: BLE001 - sent to the caller, which draws and reports it
            error = f'{type(exc).__name__}: {exc}'

    if error is None and not kept_mode:
        start_drawing()
    titles = {phase: (name, title) for name, phase, title in figures}
    kept: dict[str, bytes] = {}
    rows_of: dict[str, list] = {}
    sent: set[str] = set()
    gone = False
    while True:
        try:
            phase, rows = inp.recv()
        except Exception:  # noqa: BLE001 - EOF: the caller is gone or gave up
            gone = True
            break
        if phase is None:
            break
        if error is not None or phase not in titles or phase in sent or phase in kept:
            continue
        rows_of[phase] = rows
        if kept_mode:
            try:
                png = plots.kept_png(rows, titles[phase][1])
            except Exception as exc:  # noqa: BLE001 - sent to the caller
                error = f'{type(exc).__name__}: {exc}'
                continue
            if png is not None:
                kept[phase] = png
                continue
            kept_mode = False                   # not kept after all: draw from here on
            start_drawing()
            if error is not None:
                continue
        try:
            drawers[phase][1].send(rows)
            sent.add(phase)
        except OSError as exc:
            error = f'the drawer of {drawers[phase][2]} stopped reading ({exc})'
    drawn: dict[str, bytes] = {titles[p][0]: png for p, png in kept.items()}
    for phase, (drawer, conn, name) in drawers.items():     # every drawer reaped
        kind, value = 'error', None
        if phase in sent:
            try:
                kind, value = conn.recv()
            except (EOFError, OSError):
                value = f'the drawer of {name} ended without a figure'
        else:
            try:
                conn.send(None)                     # not asked: it ends without drawing
            except OSError:
                pass
        conn.close()
        drawer.join()
        if kind == 'ok':
            drawn[name] = value
        elif value is not None and error is None:
            error = value
    if gone:
        return
    answer = error if error is not None else {
        name: drawn[name] for name, _, _ in figures if name in drawn}
    try:
        out.send(answer)
    except OSError:
        pass
    if error is None and run_key is not None and len(rows_of) == len(figures) and drawers:
        try:
            plots.remember_figures(run_key, rows_of)    # after the answer: a few ms
        except Exception:  # noqa: BLE001 - a guess for the next run only
            pass


def second_core() -> bool:
    """
    Return True when this process may run on two cores or more.

    The helper pays off even on a busy machine: its import of matplotlib and its drawing
    run beside this process's numba start instead of after it, and two runnable processes
    get two shares of the cores.
    """
    try:
        return len(os.sched_getaffinity(0)) >= 2
    except (AttributeError, OSError):
        return (os.cpu_count() or 1) >= 2


class FigureWorker:
    """A forked helper that draws the figures of an experiment's phases (see the module)."""

    def __init__(self, process, to_child, from_child) -> None:
        self.process, self.to_child, self.from_child = process, to_child, from_child
        self.broken = False
        #: why the helper drew nothing (None: it did, or it was not asked)
        self.error: str | None = None

    @classmethod
    def start(cls, run=None) -> FigureWorker | None:
        """
        Fork the helper; None where forking is not safe or possible (draw in this process).

        `run`: a function returning a text naming what the run's figures depend on besides
        the code (called in the helper; plots.figures_kept), or None: draw every figure.
        """
        import multiprocessing

        if threading.active_count() != 1 or 'fork' not in multiprocessing.get_all_start_methods():
            return None
        ctx = multiprocessing.get_context('fork')
        child_in, to_child = ctx.Pipe(duplex=False)
        from_child, child_out = ctx.Pipe(duplex=False)
        sys.stdout.flush()
        sys.stderr.flush()
        # not a daemon: a daemon may not fork its drawers; close() reaps it, and the end
        # of its input (this process's exit, however it ends) ends it
        process = ctx.Process(target=_serve, name='figures', daemon=False,
                              args=(child_in, child_out, (to_child, from_child), run))
        try:
            process.start()
        except OSError:
            for conn in (child_in, to_child, from_child, child_out):
                conn.close()
            return None
        child_in.close()
        child_out.close()
        return cls(process, to_child, from_child)

    def phase_done(self, phase: str, episodes) -> None:
        """Send a finished phase's episodes (EpisodeResult or dicts) to be drawn now."""
        if self.broken:
            return
        rows = [{k: (e[k] if isinstance(e, dict) else getattr(e, k)) for k in _FIELDS}
                for e in episodes]
        try:
            self.to_child.send((phase, rows))
        except OSError as exc:
            self.broken = True
            self.error = f'the figure helper stopped reading ({exc})'

    def result(self) -> dict[str, bytes] | None:
        """Return {figure file name: PNG bytes} of the phases sent (waits), or None: draw them."""
        answer = None
        try:
            if not self.broken:
                self.to_child.send((None, None))
                answer = self.from_child.recv()
        except Exception as exc:  # noqa: BLE001 - the helper died: the caller draws
            answer = None
            self.error = self.error or f'the figure helper ended without an answer ({exc!r})'
        finally:
            self.close()
        if isinstance(answer, str):
            self.error = answer
        if answer is not None and not isinstance(answer, (str, dict)):
            self.error = f'the figure helper answered {type(answer).__name__}'
        if self.error is None and self.process.exitcode not in (0, None):
            self.error = f'the figure helper exited with status {self.process.exitcode}'
        return answer if isinstance(answer, dict) and self.error is None else None

    def close(self) -> None:
        """Stop the helper (it sees the end of its input) and reap it."""
        for conn in (self.to_child, self.from_child):
            conn.close()
        self.process.join()
