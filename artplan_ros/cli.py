# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The `artplan` command line (also `python -m artplan_ros`).

    artplan run --scenarios FILE [--engine graph|inprocess] [--seed N] [--knowledge FILE]
                [--out DIR] [--bag] [--namespace NS] [--strict] [--live [--live-port 8765]]
    artplan experiment [--engine graph|inprocess] [--seed N | --seeds A-B|A,B,..]
                [--test FILE]... [--random-sets K] [--out DIR] [--strict]
    artplan cluster GRIDS.npz --mode shadowed|fuzzy|art1 [--rho R] [--beta B] [--alpha A]
                [--cmax C] [--json]

Errors in arguments or input files exit with status 2 and one line naming the
file and the problem; a run whose knowledge could not be saved, or whose
knowledge file is in use by another run, exits 1 with `artplan run: error: ...`;
any other failure exits 1 with one line (set ARTPLAN_DEBUG=1 for the traceback).
"""

from __future__ import annotations

import argparse
from datetime import datetime
import gc
import json
import os
from pathlib import Path
import sys
from typing import Callable

DEFAULT_SEED = 0
SEED_MAX = 2**31 - 1
EXIT_USAGE = 2


class CliError(ValueError):
    """A bad argument or input file: printed as one line, exit status 2."""


def one_line(text: object) -> str:
    """Collapse a message to one line (YAML and numpy errors span several)."""
    return ' '.join(str(text).split())


class _Parser(argparse.ArgumentParser):
    """argparse whose usage errors are one line (and exit 2, as argparse does)."""

    def error(self, message: str):
        self.exit(
            EXIT_USAGE, f'{self.prog}: error: {one_line(message)} (see {self.prog} --help)\n')


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'seed must be an integer, got {text!r}') from None
    if not 0 <= value <= SEED_MAX:
        raise argparse.ArgumentTypeError(f'seed must be 0..{SEED_MAX}, got {value}')
    return value


MAX_SEEDS = 1000
MAX_RANDOM_SETS = 100


def _seeds(text: str) -> list[int]:
    """--seeds: an inclusive range A-B or a comma list A,B,C (no repeats)."""
    text = text.strip()
    if '-' in text and ',' not in text:
        lo, _, hi = text.partition('-')
        a, b = _seed(lo.strip()), _seed(hi.strip())
        if a > b:
            raise argparse.ArgumentTypeError(f'seed range {text!r} is empty (A-B needs A <= B)')
        if b - a + 1 > MAX_SEEDS:
            raise argparse.ArgumentTypeError(
                f'at most {MAX_SEEDS} seeds, {text!r} has {b - a + 1}')
        return list(range(a, b + 1))
    seeds = [_seed(part.strip()) for part in text.split(',')]
    if len(set(seeds)) != len(seeds):
        raise argparse.ArgumentTypeError(f'a seed is repeated in {text!r}')
    if len(seeds) > MAX_SEEDS:
        raise argparse.ArgumentTypeError(f'at most {MAX_SEEDS} seeds, {text!r} has {len(seeds)}')
    return seeds


def _random_sets(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'must be an integer, got {text!r}') from None
    if not 0 <= value <= MAX_RANDOM_SETS:
        raise argparse.ArgumentTypeError(f'must be 0..{MAX_RANDOM_SETS}, got {value}')
    return value


def _unit(name: str, lo: float, hi: float, lo_open: bool = False):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f'{name} must be a number, got {text!r}') from None
        if not (value > lo if lo_open else value >= lo) or not value <= hi:
            raise argparse.ArgumentTypeError(
                f"{name} must be in {'(' if lo_open else '['}{lo}, {hi}], got {text}")
        return value
    return parse


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'must be an integer, got {text!r}') from None
    if value < 1:
        raise argparse.ArgumentTypeError(f'must be at least 1, got {value}')
    return value


def _port(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'port must be an integer, got {text!r}') from None
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f'port must be 1..65535, got {value}')
    return value


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog='artplan', description='Robot planning by reinforcement learning and a '
                "shadowed fuzzy ART network (Jerbic, Grolinger & Vranjes): runs, the paper's "
                'section-4 experiment, and the ART clusterer.')
    sub = p.add_subparsers(
        dest='command', metavar='{run,experiment,cluster}', parser_class=_Parser)
    sub.required = True

    r = sub.add_parser(
        'run', help='one robot solves a scenario file in order, learning as it goes')
    r.add_argument('--scenarios', required=True, metavar='FILE', help='scenario YAML file')
    r.add_argument('--engine', choices=('graph', 'inprocess'), default='graph',
                   help='graph: the ROS 2 node processes; inprocess: the core library (default '
                        'graph)')
    r.add_argument('--seed', type=_seed, default=DEFAULT_SEED, help="the planner's seed")
    r.add_argument('--knowledge', metavar='FILE',
                   help='knowledge file: loaded at start if it exists, saved at the end')
    r.add_argument('--out', metavar='DIR', help='output directory (default out/run-<time>)')
    r.add_argument('--bag', action='store_true',
                   help='record a bag of the graph run under bags/<DIR name>/run/')
    r.add_argument('--namespace', metavar='NS',
                   help="namespace of the graph's nodes (default /artplan/<run id>: a run of its "
                        'own)')
    r.add_argument('--strict', action='store_true',
                   help='a parameter name no node declares is an error, not a warning (graph)')
    r.add_argument('--live', action='store_true',
                   help='serve the running graph to Foxglove (ws://localhost:PORT, Foxglove '
                        'WebSocket protocol)')
    r.add_argument('--live-port', type=_port, default=None, metavar='PORT',
                   help='port of the live view (default 8765; implies --live)')
    r.set_defaults(func=cmd_run)

    e = sub.add_parser('experiment', help="the paper's section 4 on the embedded default sets")
    e.add_argument('--engine', choices=('graph', 'inprocess'), default='graph',
                   help='graph (default) or inprocess')
    which = e.add_mutually_exclusive_group()
    which.add_argument('--seed', type=_seed, default=DEFAULT_SEED,
                       help='seed of the planners and of the random training order (default 0)')
    which.add_argument('--seeds', type=_seeds, metavar='A-B|A,B,..',
                       help='run the protocol once per seed (inclusive range or comma list) into '
                            'DIR/seed-<n>/; report per-seed rows and mean ± sd')
    e.add_argument('--test', action='append', metavar='FILE',
                   help='scenario file of the test phase instead of the default random set '
                        '(may be repeated)')
    e.add_argument('--random-sets', type=_random_sets, default=0, metavar='K',
                   help='also test on K random sets generated from the generator seeds '
                        '1000..1000+K-1 (written to DIR/scenarios/random-s<seed>.yaml)')
    e.add_argument('--out', metavar='DIR', help='output directory (default out/experiment-<time>)')
    e.add_argument('--strict', action='store_true',
                   help='a parameter name no node declares is an error, not a warning (graph)')
    e.set_defaults(func=cmd_experiment)

    c = sub.add_parser('cluster', help="cluster the array 'grids' (P x n x m, 0/1) of an .npz")
    c.add_argument('grids', metavar='GRIDS.npz')
    c.add_argument('--mode', required=True, choices=('shadowed', 'fuzzy', 'art1'))
    c.add_argument('--rho', type=_unit('rho', 0.0, 1.0), help='vigilance / similarity coefficient')
    c.add_argument('--beta', type=_unit('beta', 0.0, 1.0, lo_open=True), help='learning rate')
    c.add_argument('--alpha', type=_unit('alpha', 0.0, float('inf')),
                   help='choice parameter (fuzzy)')
    c.add_argument('--cmax', type=_positive_int, help='maximum cluster centres (shadowed)')
    c.add_argument('--json', action='store_true', help='print {"labels": [...], "n_classes": N}')
    c.set_defaults(func=cmd_cluster)
    return p


# ---------------------------------------------------------------------------
# helpers


def _out_dir(arg: str | None, command: str) -> Path:
    """--out, or out/<command>-<timestamp> (made unique); created here."""
    if arg:
        out = Path(arg)
    else:
        stamp = datetime.now().strftime('%Y%m%d-%H%M%S')
        out = Path('out') / f'{command}-{stamp}'
        i = 2
        while out.exists():
            out = Path('out') / f'{command}-{stamp}-{i}'
            i += 1
    if out.exists() and not out.is_dir():
        raise CliError(f'{out}: --out exists and is not a directory')
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CliError(
            f'{out}: cannot create the output directory ({exc.strerror or exc})') from None
    return out


def _progress_factory(enabled: bool = True):
    """Return a tqdm bar per phase showing the episode, the class count N and k."""
    def factory(phase: str, total: int):
        start_up_over()
        if not enabled:
            return None, lambda: None
        from tqdm import tqdm
        bar = tqdm(total=total, desc=f'{phase:>15}', unit='ep', file=sys.stderr,
                   dynamic_ncols=True, leave=True)

        def update(res) -> None:
            bar.set_postfix_str(f'episode {res.index + 1}, N={res.n_classes}, '
                                f'k={res.knowledge_level:.2f}', refresh=False)
            bar.update(1)
        return update, bar.close
    return factory


def _engine(name: str, args=None):
    from .experiment import make_engine
    if name != 'graph' or args is None:
        return make_engine(name)
    kw = {'strict': bool(getattr(args, 'strict', False))}
    if getattr(args, 'namespace', None):
        kw['namespace'] = args.namespace
    return make_engine(name, **kw)


def _print_paths(files: dict) -> None:
    print('wrote:')
    for label, path in files.items():
        print(f'  {label:<22} {path}')


# ---------------------------------------------------------------------------
# commands


def cmd_run(args) -> int:
    from .core.persistence import check_not_locked, load_knowledge
    from .experiment import read_scenarios, run_file
    from .results import summarize, write_results

    scenarios_file = Path(args.scenarios)
    read_scenarios(scenarios_file)                      # fail fast, exit 2, before any process
    knowledge = Path(args.knowledge) if args.knowledge else None
    if knowledge is not None:
        if knowledge.exists():
            load_knowledge(knowledge)                   # refuse a bad file before running
        elif not knowledge.parent.is_dir():
            raise CliError(f"{knowledge}: the knowledge file's directory does not exist")
        # one writer at a time: refuse before any process
        check_not_locked(knowledge)
    if args.bag and args.engine != 'graph':
        raise CliError('--bag records the graph run: it needs --engine graph')
    if args.namespace and args.engine != 'graph':
        raise CliError("--namespace places the graph's nodes: it needs --engine graph")
    live = args.live or args.live_port is not None
    if live and args.engine != 'graph':
        raise CliError('--live serves the graph run: it needs --engine graph')
    out = _out_dir(args.out, 'run')
    engine = _engine(args.engine, args)
    if live:
        engine.graph_kwargs['live_port'] = args.live_port or 8765
        print(
            f'live view: connect Foxglove to ws://localhost:{args.live_port or 8765}',
            file=sys.stderr,
        )
    output = run_file(scenarios_file, engine, seed=args.seed, out_dir=out,
                      knowledge=knowledge, bag=args.bag, progress_factory=_progress_factory())
    summary = summarize(output.episodes, command='run', engine=args.engine, seed=args.seed,
                        scenarios=str(scenarios_file), wall_time_s=round(output.wall_time_s, 3))
    results = out / 'results.json'
    write_results(results, output.episodes, summary)
    s = summary['phases'].get('run', {})
    print(f"run: {s.get('episodes', 0)} episodes, {s.get('reached_goal', 0)} reached the goal, "
          f"{s.get('used_plan', 0)} followed a stored plan, N={s.get('classes', 0)} classes, "
          f"k={s.get('k_final', 0.0):.3f} ({args.engine}, {output.wall_time_s:.1f} s)")
    files = {'results': results, **output.files}
    _print_paths(files)
    print(f'output directory: {out}')
    return 0


def _write_seed_outputs(out: Path, output, engine: str, seed: int, data_dir: Path,
                        tests: list, figures: bool = True,
                        drawn: Callable[[], dict[str, bytes] | None] | None = None
                        ) -> tuple[dict, list[Path]]:
    """
    results.json, knowledge.csv, report.md (and the figures) of one seed's protocol.

    `drawn`: a function returning the figures drawn ahead ({file name: PNG bytes},
    _FiguresAhead.result), called once results.json and knowledge.csv are written (the
    figures may still be drawing meanwhile); its figures are written as they are, and
    without them (None) they are drawn here.
    """
    from .report import write_report
    from .results import summarize, write_knowledge_csv, write_results

    summary = summarize(output.episodes, command='experiment', engine=engine,
                        seed=seed, data=str(data_dir),
                        test_files={name: str(path) for name, path in tests},
                        wall_time_s=round(output.wall_time_s, 3),
                        phase_wall_time_s={k: round(v, 3) for k, v in output.phase_times.items()})
    write_results(out / 'results.json', output.episodes, summary)
    write_knowledge_csv(out / 'knowledge.csv', output.episodes)
    figs: list[Path] = []
    drawn = drawn() if figures and drawn is not None else None
    if figures and drawn is not None:
        for name, png in drawn.items():
            (out / name).write_bytes(png)
            figs.append(out / name)
    elif figures:
        from .plots import plot_experiment
        figs = plot_experiment(output.episodes, out)
    write_report(out / 'report.md', summary, [str(f) for f in figs])
    return summary, figs


class _FiguresAhead:
    """
    A progress factory that draws an experiment's figures before the run returns.

    Over the graph this process only waits for result rows. At the first episode a
    thread imports the plotting module (matplotlib, about a second); once the phases of
    the three figures (train-organized, train-random and `test`, the first test set) have
    all their episodes it draws them to PNG bytes, while bringup stops the nodes (seconds
    of waiting here). In process, `worker` (figure_worker.FigureWorker, forked before the
    run) draws each figure on the other core as soon as its phase is done. The episodes
    are those the run returns, so the figures are the ones plot_experiment draws after
    the run; the files are written only when the run succeeded (_write_seed_outputs).
    Any failure leaves the drawing to it.
    """

    def __init__(self, factory, worker=None):
        import threading

        self.factory = factory
        self.worker = worker
        self.rows: dict[str, list] = {}
        self.totals: dict[str, int] = {}
        self.complete = threading.Event()
        self.drawn: dict[str, bytes] | None = None
        self.thread = threading.Thread(target=self._draw, name='figures-ahead', daemon=True)

    def __call__(self, phase: str, total: int):
        if self.worker is None and not self.totals:
            self.thread.start()
        self.totals[phase], self.rows[phase] = total, []
        update, close = self.factory(phase, total)

        def wrapped(res) -> None:
            self.rows[phase].append(res)
            if update is not None:
                update(res)
            if len(self.rows[phase]) == total and self.worker is not None:
                self.worker.phase_done(phase, self.rows[phase])
            if all(p in self.totals and len(self.rows[p]) >= self.totals[p]
                   for p in self._phases()):
                self.complete.set()
        return wrapped, close

    @staticmethod
    def _phases() -> tuple[str, ...]:
        return ('train-organized', 'train-random', 'test')

    def _draw(self) -> None:
        try:
            from .plots import FIGURES, phase_png
        except Exception:  # noqa: BLE001 - the main thread's import reports it
            return
        self.complete.wait()
        try:
            self.drawn = {name: phase_png(self.rows[phase], title)
                          for name, phase, title in FIGURES}
        except Exception:  # noqa: BLE001 - drawn again after the run, where it is reported
            self.drawn = None

    def result(self) -> dict[str, bytes] | None:
        """Return the figures drawn ahead (waiting for the drawing), or None: draw them."""
        if self.worker is not None:
            drawn = self.worker.result()
            if self.worker.error is not None:           # loudly: then drawn here
                print(f'artplan experiment: warning: {one_line(self.worker.error)}; the figures '
                      'are drawn in this process', file=sys.stderr)
            return drawn if self.complete.is_set() else None
        if not self.complete.is_set():
            return None
        self.thread.join()
        return self.drawn


def cmd_experiment(args) -> int:
    return _experiment(args, args.figure_worker)       # _main started it (and closes it)


def _figure_worker(args):
    """
    Return the figure helper of a one-seed in-process experiment on two cores (else None).

    Started by _main right after numpy's import (the helper inherits it; its import of
    matplotlib then runs beside the program's other imports).
    """
    if args.command == 'experiment' and args.seeds is None and args.engine == 'inprocess':
        from .figure_worker import FigureWorker, second_core
        if second_core():                   # before the run: a small fork
            import numpy  # noqa: F401 - ours anyway: the helper's matplotlib needs it too
            return FigureWorker.start(run=lambda: _figures_run(args))
    return None


def _figures_run(args) -> str:
    """
    Return what a one-seed experiment's figures depend on besides the code (FigureWorker's guess).

    The seed, the scenario and parameter files as they are now (path, size, time: the
    training file, the test files or the default random set, the parameter file) and
    numpy's install: the same text again says the figures drawn last time are drawn
    again (plots.figures_kept). Called in the figure helper, without numpy.
    """
    from .code_cache import file_text, installed
    from .share import default_params_file, share_file

    training = share_file('config', 'scenarios', 'training.yaml')
    tests = ([Path(t) for t in args.test] if args.test else
             [training.parent / 'random.yaml'] if training is not None else [])
    files = [training, *tests, default_params_file()]
    return json.dumps([args.seed, args.random_sets, installed('numpy'),
                       [file_text(f.resolve()) if f is not None else None for f in files]])


def _experiment(args, worker) -> int:
    from .experiment import choose_test_sets, read_scenarios, run_experiment, scenarios_dir
    from .report import measurements, PAPER, ROW_LABELS, spread_measurements

    for path in args.test or ():
        read_scenarios(path)                        # fail fast, exit 2, before any output
    data_dir = scenarios_dir()
    out = _out_dir(args.out, 'experiment')
    tests = choose_test_sets(args.test, args.random_sets, out, data_dir)
    if args.seeds is None:
        progress = _progress_factory()
        ahead = (_FiguresAhead(progress) if args.engine == 'graph' else
                 _FiguresAhead(progress, worker) if worker is not None else None)
        engine = _engine(args.engine, args)
        if args.engine == 'inprocess' and worker is not None:
            engine.fork_phases = True           # two cores: train-organized beside the rest
        output = run_experiment(engine, seed=args.seed, out_dir=out,
                                data_dir=data_dir, tests=tests,
                                progress_factory=ahead or progress)
        summary, figures = _write_seed_outputs(
            out, output, args.engine, args.seed, data_dir, tests,
            drawn=ahead.result if ahead is not None else None)
        cells = measurements(summary)
        print(f'experiment ({args.engine}, seed {args.seed}, {output.wall_time_s:.1f} s):')
        extra = output.files
    else:
        summary, figures, wall = _experiment_over_seeds(args, out, data_dir, tests)
        cells = spread_measurements(summary)
        print(f"experiment ({args.engine}, seeds {', '.join(map(str, args.seeds))}, {wall:.1f} "
              f's), '
              f'mean ± sd:')
        extra = {f'seed-{s}': out / f'seed-{s}' for s in args.seeds}
    for key, label in ROW_LABELS.items():
        print(f'  {label}: {cells[key]}  [paper: {PAPER[key]}]')
    files = {'results': out / 'results.json', 'knowledge.csv': out / 'knowledge.csv'}
    files.update({f.stem: f for f in figures})
    files['report'] = out / 'report.md'
    files.update(extra)
    _print_paths(files)
    print(f'output directory: {out}')
    return 0


def _experiment_over_seeds(args, out: Path, data_dir: Path, tests: list):
    """`--seeds`: the protocol per seed (its files in seed-<n>/), then the spread over seeds."""
    from .experiment import run_experiments
    from .plots import plot_experiment
    from .report import write_report
    from .results import summarize_seeds, write_knowledge_csv, write_results

    per_seed: list[dict] = []

    def on_seed(seed: int, output) -> None:
        per_seed.append(_write_seed_outputs(output.out_dir, output, args.engine, seed, data_dir,
                                            tests, figures=False)[0])

    runs = run_experiments(_engine(args.engine, args), args.seeds, out_dir=out, data_dir=data_dir,
                           tests=tests, progress_factory=_progress_factory(), on_seed=on_seed)
    summary = summarize_seeds(per_seed, command='experiment', engine=args.engine,
                              data=str(data_dir),
                              test_files={name: str(path) for name, path in tests},
                              wall_time_s=round(runs.wall_time_s, 3))
    episodes = runs.episodes
    write_results(out / 'results.json', episodes, summary)
    write_knowledge_csv(out / 'knowledge.csv', episodes)
    figures = plot_experiment(episodes, out)
    write_report(out / 'report.md', summary, [str(f) for f in figures])
    return summary, figures, runs.wall_time_s


def load_grids(path: str | Path):
    """Return the array 'grids' of an .npz as uint8 (P, n, m) of 0/1; CliError if it is bad."""
    import zipfile

    import numpy as np

    path = Path(path)
    if not path.exists():
        raise CliError(f'{path}: no such file')
    if path.is_dir():
        raise CliError(f'{path}: is a directory, not an .npz file')
    try:
        data = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:
        raise CliError(f'{path}: not a readable .npz file ({one_line(exc)})') from None
    if not hasattr(data, 'files'):
        raise CliError(f"{path}: is a single .npy array, expected an .npz with an array 'grids'")
    with data:
        if 'grids' not in data.files:
            found = ', '.join(data.files) or 'none'
            raise CliError(f"{path}: no array 'grids' (arrays found: {found})")
        try:
            grids = data['grids']
        except (ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:
            raise CliError(f"{path}: cannot read the array 'grids' ({one_line(exc)})") from None
    if grids.dtype.kind not in 'biuf':
        raise CliError(f"{path}: 'grids' has dtype {grids.dtype}; expected bool or numbers 0/1")
    if grids.ndim != 3:
        raise CliError(f"{path}: 'grids' has shape {tuple(grids.shape)}; expected 3 dimensions "
                       'P x n x m')
    if 0 in grids.shape:
        raise CliError(f"{path}: 'grids' has shape {tuple(grids.shape)}; every dimension must be "
                       'at least 1')
    if grids.dtype.kind != 'b':
        bad = ~((grids == 0) | (grids == 1))
        if bad.any():
            idx = tuple(int(i) for i in np.argwhere(bad)[0])
            raise CliError(f"{path}: 'grids' must hold only 0 and 1; found {grids[idx]!r} at "
                           f'index {idx}')
    return grids.astype(np.uint8)


def cluster_labels(grids, mode: str, rho=None, beta=None, alpha=None, cmax=None) -> list[int]:
    """
    Fit the chosen core.art network on the grids in order; the labels its fit returns.

    fuzzy: the grids are complement coded first (FuzzyART.prepare_data: artlib's
    preparation with the data bounds fixed at 0 and 1), as the library expects.
    """
    from .core import art

    given = {k: v for k, v in (('rho', rho), ('beta', beta), ('alpha', alpha), ('c_max', cmax))
             if v is not None}
    if mode == 'shadowed':
        return [int(v) for v in art.ShadowedART(**{**art.RECOGNIZER_DEFAULTS, **given}).fit(grids)]
    if mode == 'fuzzy':
        model = art.FuzzyART(**given)
        return [int(v) for v in model.fit(art.FuzzyART.prepare_data(grids))]
    if mode == 'art1':
        return [int(v) for v in art.ART1(**given).fit(grids)]
    raise CliError(f'unknown mode {mode!r}')


_CLUSTER_FLAGS = {'shadowed': {'rho', 'beta', 'cmax'}, 'fuzzy': {'rho', 'beta', 'alpha'},
                  'art1': {'rho'}}


def cmd_cluster(args) -> int:
    given = {k for k in ('rho', 'beta', 'alpha', 'cmax') if getattr(args, k) is not None}
    unused = sorted(given - _CLUSTER_FLAGS[args.mode])
    if unused:
        raise CliError(f'--mode {args.mode} does not use ' + ', '.join(f'--{k}' for k in unused))
    grids = load_grids(args.grids)
    start_up_over()
    labels = cluster_labels(grids, args.mode, args.rho, args.beta, args.alpha, args.cmax)
    n_classes = len(set(labels))
    if args.json:
        print(json.dumps({'labels': labels, 'n_classes': n_classes}))
    else:
        print(f'{args.grids}: {len(labels)} grids, {n_classes} classes ({args.mode})')
        print('labels: ' + ' '.join(str(v) for v in labels))
    return 0


# ---------------------------------------------------------------------------


#: set while the program's start-up runs without the cyclic garbage collector (main)
_START_UP: list[bool] = []


def start_up_over() -> None:
    """
    End the program's start-up: its objects frozen out of the collector, the collector on.

    A command calls it where its long work begins (a phase's progress bar, a fit). The
    imports of numpy, numba and the rest build a million objects and made the collector
    run 300 times (0.15 s of the in-process experiment); frozen (gc.freeze) they are
    never traversed again, and the work's own garbage is collected as usual.
    """
    if _START_UP:
        _START_UP.clear()
        gc.freeze()
        gc.enable()


def main(argv: list[str] | None = None) -> int:
    """
    Entry point of the console script; returns the exit status.

    As the program (no `argv`), the start-up runs without the cyclic collector
    (start_up_over) and the objects left at the end are frozen: the interpreter's exit
    then skips collecting them (0.2 s with numba loaded) and the system frees them;
    numba does not import coverage unless a measurement runs, and OpenBLAS starts no
    worker threads unless the user set a thread count (lean_imports).
    """
    if argv is None:
        from .lean_imports import one_blas_thread, skip_idle_coverage
        skip_idle_coverage()            # numba's import of coverage: 0.05 s, for nothing here
        one_blas_thread()               # OpenBLAS's spinning workers: 0.25 s of CPU (2 cores)
        if gc.isenabled():
            gc.disable()
            _START_UP.append(True)
    try:
        return _main(argv)
    finally:
        if argv is None:
            start_up_over()
            gc.freeze()


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:       # argparse: --help (0) or a usage error (2)
        return int(exc.code or 0)
    worker = args.figure_worker = _figure_worker(args)  # its matplotlib beside our imports
    try:
        return _command(args)
    finally:
        if worker is not None:
            worker.close()          # done already, unless the command stopped before its run


def _command(args) -> int:
    """Run the parsed command; its errors as one line and an exit status."""
    from .core.persistence import KnowledgeFileError, KnowledgeInUse, KnowledgeNotSaved
    from .core.scenarios import ScenarioError
    from .experiment import ExperimentError
    from .results import ResultsError

    try:
        return int(args.func(args) or 0)
    except (CliError, ScenarioError, KnowledgeFileError, ExperimentError, ResultsError) as exc:
        print(f'artplan {args.command}: error: {one_line(exc)}', file=sys.stderr)
        return EXIT_USAGE
    except (
        KnowledgeNotSaved,
        KnowledgeInUse,
    ) as exc:  # the run failed: nothing learned is lost silently
        print(f'artplan {args.command}: error: {one_line(exc)}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f'artplan {args.command}: interrupted', file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - one line, never a traceback (unless debugging)
        if os.environ.get('ARTPLAN_DEBUG'):
            raise
        text = str(exc).strip() or type(exc).__name__    # a failed run: its detail may span lines
        print(f'artplan {args.command}: failed: {text}', file=sys.stderr)
        return 1


if __name__ == '__main__':
    sys.exit(main())
