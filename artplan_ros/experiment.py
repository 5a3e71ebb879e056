# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The paper's section-4 protocol and single runs, over either engine.

A *phase* is one robot lifetime: a planner seeded once with the seed, an
experience loaded from a knowledge file (or fresh), the scenarios solved in the
given order, the experience saved to a knowledge file. Both engines run a phase
the same way (docs/architecture.md), so a seed gives the same episodes; over the
graph an experiment's phases share one graph start (GraphEngine.run_phases: a new
core planner and the phase's knowledge per phase).

The experiment (docs/paper-readings.md):
  train-organized  a robot with no experience, config/scenarios/training.yaml in file order;
  train-random     a fresh robot, the same 134 samples in a seeded random order;
  test             the robot trained in random order (its knowledge file) solving
                   config/scenarios/random.yaml (or `--test FILE`), and, with
                   `--random-sets K`, each of K generated random sets, every one
                   from the same trained knowledge.
`run_experiments` repeats the protocol for several seeds (`--seeds`), each
seed in its own folder seed-<n>/.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
import random
import shutil
import time
from typing import Callable, Sequence

from .core.scenarios import dump_scenarios, load_scenarios, Scenario, ScenarioError
from .core.types import EpisodeResult
from .share import default_params_file, share_file

ENGINES = ('graph', 'inprocess')
PHASE_FILES = {'train-organized': 'training.yaml', 'train-random': 'training.yaml',
               'test': 'random.yaml'}
#: the training run whose knowledge every test phase starts from (docs/paper-readings.md part 3)
TEST_KNOWLEDGE = 'random.json'
Progress = Callable[[EpisodeResult], None]


class ExperimentError(ValueError):
    """A problem with the experiment's inputs; the message names the file and the problem."""


def scenarios_dir() -> Path:
    """config/scenarios: share/artplan_ros/config/scenarios (ament index) or the source tree's."""
    found = share_file('config', 'scenarios', 'training.yaml')
    if found is None:
        raise ExperimentError('config/scenarios: the embedded default scenarios (training.yaml, '
                              'random.yaml) are missing')
    return found.parent


def read_scenarios(path: str | Path) -> list[Scenario]:
    """Load scenarios; an error the parser did not name is still a ScenarioError (no traceback)."""
    try:
        return load_scenarios(path)
    except ScenarioError:
        raise
    except (ValueError, TypeError, AttributeError) as exc:
        raise ScenarioError(f'{path}: malformed scenario file ({exc})') from None


def random_order(n: int, seed: int) -> list[int]:
    """Return the train-random sample order: a permutation of range(n) from random.Random(seed)."""
    order = list(range(n))
    random.Random(seed).shuffle(order)
    return order


# ---------------------------------------------------------------------------
# engines


def core_params(params_file: str | Path | None = None) -> dict[str, dict]:
    """
    Return the core constructor arguments the graph's parameter file gives the nodes.

    Reads config/artplan.yaml (the file bringup passes to every node; `/**` and
    `/**/<node>` keys) and keeps, per node, the keys that are keyword arguments
    of its core object: planner -> Planner, vision -> VisionSensor, recognizer ->
    Experience (knowledge_reading + ShadowedART). So the in-process engine runs
    with the values the graph runs with.
    """
    import yaml

    from .core.files import load_yaml

    if params_file is None:
        params_file = default_params_file()
    if params_file is None:
        return {}
    path = Path(params_file)
    try:
        doc = load_yaml(path.read_text(encoding='utf-8')) or {}
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ExperimentError(f'{path}: cannot read the parameter file ({exc})') from None
    if not isinstance(doc, dict):
        raise ExperimentError(f'{path}: expected a mapping of node keys')

    def section(key: str) -> dict:
        sec = doc.get(key) or {}
        vals = sec.get('ros__parameters', {}) if isinstance(sec, dict) else {}
        return vals if isinstance(vals, dict) else {}

    out: dict[str, dict] = {}
    for node, keys in _core_keys().items():
        merged = {**section('/**'), **section(f'/**/{node}'), **section(node)}
        vals = {k: v for k, v in merged.items() if k in keys}
        if vals:
            out[node] = vals
    return out


def _core_keys() -> dict[str, set[str]]:
    """
    Per node, the parameter names that are keyword arguments of its core object.

    Read from the signatures once per version of the code (code_cache.py): importing
    core/art.py (numba) only for them cost the CLI a quarter of a second before a graph
    could start.
    """
    from .code_cache import cached

    return {k: set(v) for k, v in cached('core-keys', _read_core_keys).items()}


def _read_core_keys() -> dict[str, list[str]]:
    """_core_keys() from the constructors' signatures (imports core/art.py: numba)."""
    import inspect

    from .core.art import ShadowedART
    from .core.planner import PARAMETERS as PLANNER_PARAMS
    from .core.vision import VisionSensor

    def kwargs_of(fn) -> set[str]:
        return {n for n, p in inspect.signature(fn).parameters.items()
                if n != 'self' and p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)}

    return {'planner': sorted(PLANNER_PARAMS), 'vision': sorted(kwargs_of(VisionSensor.__init__)),
            'recognizer': sorted(kwargs_of(ShadowedART.__init__) | {'knowledge_reading'})}


def with_overrides(base: dict[str, dict], overrides: dict | None) -> dict[str, dict]:
    """
    Return core_params() with a graph run's overrides applied.

    core_params() updated by a graph run's parameter overrides ({'rho': 0.6} or
    {'recognizer': {...}}, as graph.split_params reads them), core keys only.
    """
    from .graph import split_params

    common, per_node = split_params(overrides)
    out = {node: dict(vals) for node, vals in base.items()}
    for node, keys in _core_keys().items():
        vals = {**{k: v for k, v in common.items() if k in keys},
                **{k: v for k, v in per_node.get(node, {}).items() if k in keys}}
        if vals:
            out.setdefault(node, {}).update(vals)
    return out


def initiate_knowledge(training: Sequence[Scenario], path: Path, params: dict[str, dict]) -> Path:
    """
    Write the initiation phase (sec. 3.2.2, steps 2-7) as a knowledge file.

    The initiation phase (sec. 3.2.2, steps 2-7) as a knowledge file: a fresh robot's network
    initiated with the CCS centres among all the training structures (the views the robot
    will see at each training start), with an empty plan library. Both engines' training
    phases start from it, so they see the same network.

    The file is a function of the views, the recognizer's parameters and the code, so it
    is kept per version of them (code_cache.py): a repeated experiment writes the same
    bytes without numba's start (about half a second) and CCS in this process.
    """
    import hashlib
    import json

    import numpy as np

    from .code_cache import cached, installed
    from .core.persistence import KnowledgeFileError, write_atomic
    from .core.vision import VisionSensor

    views = VisionSensor(**params.get('vision', {})).structure_views(training)
    recognizer = params.get('recognizer', {})
    inputs = json.dumps({'recognizer': recognizer, 'shape': list(views.shape),
                         'views': hashlib.sha256(views.tobytes()).hexdigest(),
                         'numpy': np.__version__, 'numba': installed('numba'),
                         'llvmlite': installed('llvmlite')},
                        sort_keys=True, default=str)

    def compute() -> str:
        return _initiated_bytes(views, recognizer).decode('utf-8')

    # written atomically by cached(); validated (checksum, network) wherever it is loaded
    data = cached('initiated', compute, inputs).encode('utf-8')
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        write_atomic(path, data)
    except OSError as exc:                  # as save_knowledge says it
        raise KnowledgeFileError(f'{path}: cannot save knowledge ({exc.strerror or exc})'
                                 ) from exc
    return path


def _initiated_bytes(views, recognizer: dict) -> bytes:
    """Return the knowledge file of a fresh network initiated with `views` (CCS, numba)."""
    from .core.experience import Experience
    from .core.persistence import encode_state

    experience = Experience(**recognizer)
    experience.initiate(views)
    return encode_state(experience.to_state())


class InprocessEngine:
    """
    Runs a phase with the core library in this process (core/engine.run_scenarios).

    With `fork_phases` (the CLI's single-seed experiment on two cores) an experiment's
    first phase, whose knowledge no later phase reads (train-organized), runs in a forked
    copy of this process once plan[0]'s knowledge is loaded, beside the other phases
    (run_phases, _ForkedPhase): the same code on the same inputs, so the same episodes
    and knowledge files, in about half the time of the episodes.
    """

    name = 'inprocess'

    def __init__(self, params: dict | None = None, fork_phases: bool = False):
        self.params = params if params is not None else core_params()
        self.fork_phases = fork_phases
        #: shortest path lengths known ahead, by core.shortest.scenario_digest
        self.shortest: dict[str, int] = {}

    def know_shortest(self, scenarios: Sequence[Scenario]) -> None:
        """
        Learn the shortest path lengths of the scenarios that phases will run.

        Kept per scenario (core.shortest.lengths_of), so the phases of a repeated
        experiment neither import scipy's graph routines nor search each map again (0.04-
        0.05 s of CPU in each process that runs a phase).
        """
        from .core.shortest import lengths_of, scenario_digest

        unique = list({scenario_digest(s): s for s in scenarios}.items())
        lengths = lengths_of([s for _, s in unique])
        self.shortest.update((d, n) for (d, _), n in zip(unique, lengths))

    def core_params(self) -> dict[str, dict]:
        """Return the core constructor arguments this engine's phases run with."""
        return self.params

    def run_phase(self, scenarios: Sequence[Scenario], scenarios_file: Path, *, seed: int,
                  phase: str, out_dir: Path, knowledge_in: Path | None = None,
                  knowledge_out: Path | None = None, bag: bool = False,
                  progress: Progress | None = None,
                  run_name: str | None = None) -> list[EpisodeResult]:
        from .core.engine import run_scenarios
        from .core.experience import Experience
        from .core.persistence import (FALLBACK_NAME, KnowledgeLock, KnowledgeNotSaved,
                                       load_knowledge, save_with_fallback)
        from .core.planner import Planner
        from .core.shortest import scenario_digest
        from .core.vision import VisionSensor

        p = self.params
        lock = KnowledgeLock(knowledge_out).acquire() if knowledge_out is not None else None
        try:
            experience = (load_knowledge(knowledge_in) if knowledge_in is not None
                          else Experience(**p.get('recognizer', {})))
            planner = Planner(seed=seed, **p.get('planner', {}))
            vision = VisionSensor(**p.get('vision', {}))
            known = ([self.shortest.get(scenario_digest(s)) for s in scenarios]
                     if self.shortest else None)
            results = run_scenarios(scenarios, planner, experience, vision, phase=phase,
                                    start_index=0, progress=progress,
                                    shortest=known)
            if knowledge_out is not None:
                why = save_with_fallback(knowledge_out, experience, Path(out_dir) / FALLBACK_NAME)
                if why is not None:
                    raise KnowledgeNotSaved(f'knowledge not saved: {why}')
        finally:
            if lock is not None:
                lock.release()
        return results

    def forks(self, plan: Sequence[PlannedPhase]) -> bool:
        """Return True when run_phases runs plan[0] in a forked copy (see the class)."""
        import threading

        return (self.fork_phases and len(plan) > 1 and threading.active_count() == 1
                and all(p.knowledge_in != plan[0].knowledge_out for p in plan[1:]))

    def run_phases(self, plan: Sequence[PlannedPhase], *, seed: int, out_dir: Path,
                   progress_factory=None) -> tuple[dict[str, list[EpisodeResult]],
                                                   dict[str, float]]:
        """
        Run plan[0] in a forked copy and the other phases here; ({run name: episodes}, seconds).

        plan[0]'s knowledge is checked first (and whatever kernels that loads, numba's for a
        large network, are shared by the copy); its episodes come back through a pipe, its
        progress bar is shown when they are in. An error of the copy is raised here as it was
        raised there.
        """
        from .core import engine, planner, vision  # noqa: F401 - run_phase's, before the fork
        from .core.persistence import load_knowledge

        first = plan[0]
        if first.knowledge_in is not None:
            load_knowledge(first.knowledge_in)      # checked before the fork
        child = _ForkedPhase.start(self, first, seed, out_dir)
        by_name: dict[str, list[EpisodeResult]] = {}
        times: dict[str, float] = {}
        try:
            if child is None:                       # no fork here: in this process
                by_name[first.run_name], times[first.run_name] = _timed_phase(
                    self, first, seed, out_dir, progress_factory)
            for p in plan[1:]:
                by_name[p.run_name], times[p.run_name] = _timed_phase(
                    self, p, seed, out_dir, progress_factory)
            if child is not None:
                by_name[first.run_name], times[first.run_name] = child.result()
                _replay(progress_factory, first.run_name, by_name[first.run_name])
        finally:
            if child is not None:
                child.close()
        return ({p.run_name: by_name[p.run_name] for p in plan},
                {p.run_name: times[p.run_name] for p in plan})


def _timed_phase(engine, p: PlannedPhase, seed: int, out_dir: Path,
                 progress_factory) -> tuple[list[EpisodeResult], float]:
    """Run one planned phase in this process with its progress bar; (episodes, seconds)."""
    t0 = time.monotonic()
    progress, close = (progress_factory(p.run_name, len(p.scenarios)) if progress_factory
                       else (None, lambda: None))
    try:
        results = engine.run_phase(p.scenarios, p.file, seed=seed, phase=p.phase,
                                   out_dir=out_dir, knowledge_in=p.knowledge_in,
                                   knowledge_out=p.knowledge_out, progress=progress,
                                   run_name=p.run_name)
    finally:
        close()
    return results, time.monotonic() - t0


def _replay(progress_factory, run_name: str, episodes: list[EpisodeResult]) -> None:
    """Show a phase that ran elsewhere in its progress bar (and whatever wraps the bar)."""
    if progress_factory is None:
        return
    update, close = progress_factory(run_name, len(episodes))
    try:
        for res in episodes:
            if update is not None:
                update(res)
    finally:
        close()


def _phase_child(conn, engine, p: PlannedPhase, seed: int, out_dir: Path) -> None:
    """Run phase `p` in the forked copy; send (episodes, seconds) or the error it raised."""
    try:
        answer = ('ok', _timed_phase(engine, p, seed, out_dir, None))
    except BaseException as exc:  # noqa: BLE001 - raised again by the caller
        answer = ('error', exc)
    try:
        conn.send(answer)
    except Exception:  # noqa: BLE001 - an error that does not pickle: its text then
        try:
            conn.send(('error', ExperimentError(f'{p.run_name}: {type(answer[1]).__name__}: '
                                                f'{answer[1]}')))
        except OSError:
            pass                                    # the caller is gone
    finally:
        conn.close()


class _ForkedPhase:
    """One phase run by a forked copy of this process (InprocessEngine.run_phases)."""

    def __init__(self, process, conn, run_name: str) -> None:
        self.process, self.conn, self.run_name = process, conn, run_name

    @classmethod
    def start(cls, engine, p: PlannedPhase, seed: int, out_dir: Path) -> _ForkedPhase | None:
        """Fork the copy running `p`; None where forking is not possible (run it here)."""
        import multiprocessing
        import sys

        if 'fork' not in multiprocessing.get_all_start_methods():
            return None
        ctx = multiprocessing.get_context('fork')
        mine, theirs = ctx.Pipe(duplex=False)
        sys.stdout.flush()
        sys.stderr.flush()
        process = ctx.Process(target=_phase_child, args=(theirs, engine, p, seed, out_dir),
                              name=f'phase {p.run_name}', daemon=True)
        try:
            process.start()
        except OSError:
            mine.close()
            theirs.close()
            return None
        theirs.close()
        return cls(process, mine, p.run_name)

    def result(self) -> tuple[list[EpisodeResult], float]:
        """Wait for the copy's (episodes, seconds); raise its error, or say that it died."""
        try:
            kind, value = self.conn.recv()
        except (EOFError, OSError):
            self.process.join()
            raise ExperimentError(f'{self.run_name}: the process running the phase ended '
                                  f'without its episodes (exit status {self.process.exitcode})'
                                  ) from None
        if kind == 'error':
            raise value
        return value

    def close(self) -> None:
        """Reap the copy (it ends after its answer; one that outlives the wait is stopped)."""
        self.conn.close()
        self.process.join(timeout=5)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join()


class GraphEngine:
    """
    Runs phases over the node graph (graph.py: real processes over Fast DDS).

    `run_phase` starts the graph for one phase (graph.run_graph); `run_phases` starts it
    once for all the phases of an experiment (graph.run_graph_phases), which
    run_experiment uses unless `one_graph` is False (then one start per phase, as before).
    """

    name = 'graph'
    #: the keyword arguments of run_graph that run_graph_phases takes too
    _PHASES_KWARGS = ('namespace', 'domain_id', 'timeout', 'params_file', 'run_id', 'strict')

    def __init__(self, params: dict | None = None, env: dict | None = None,
                 bag_dir: Path | None = None, one_graph: bool = True, **graph_kwargs):
        self.params = params or {}
        self.env = env
        self.bag_dir = Path(bag_dir) if bag_dir is not None else None
        self.one_graph = one_graph
        self.graph_kwargs = graph_kwargs

    def core_params(self) -> dict[str, dict]:
        """Return the core constructor arguments the nodes run with (the file's, overridden)."""
        return with_overrides(core_params(), self.params)

    def run_phase(self, scenarios: Sequence[Scenario], scenarios_file: Path, *, seed: int,
                  phase: str, out_dir: Path, knowledge_in: Path | None = None,
                  knowledge_out: Path | None = None, bag: bool = False,
                  progress: Progress | None = None,
                  run_name: str | None = None) -> list[EpisodeResult]:
        """`run_name` (default: the phase) names the run and its bag folder."""
        from .core.persistence import copy_knowledge
        from .graph import run_graph

        knowledge = None
        if knowledge_out is not None:
            knowledge_out.parent.mkdir(parents=True, exist_ok=True)
            if knowledge_in is not None and knowledge_in != knowledge_out:
                copy_knowledge(knowledge_in, knowledge_out)     # with its journal's records
            knowledge = knowledge_out
        elif knowledge_in is not None:
            knowledge = knowledge_in
        kwargs = dict(self.graph_kwargs)
        if self.env is not None:
            kwargs['env'] = self.env
        if progress is not None:
            kwargs['progress'] = progress
        run_name = run_name or phase
        results = run_graph(scenarios_file, seed=seed, out_dir=out_dir, phase=phase,
                            start_index=0, knowledge=knowledge, bag=bag, params=self.params,
                            run_name=run_name, **kwargs)
        if bag:
            self._gather_bag(Path(out_dir), run_name)
        return results

    def _gather_bag(self, out_dir: Path, run_name: str) -> None:
        """Move the run's bag to bag_dir/<run_name> (every phase's bag in one place)."""
        if self.bag_dir is None:
            return
        src = out_dir / 'bags' / run_name
        if src.is_dir() and src.resolve() != (self.bag_dir / run_name).resolve():
            self.bag_dir.mkdir(parents=True, exist_ok=True)
            dst = self.bag_dir / run_name
            if dst.exists():
                shutil.rmtree(dst)
            shutil.move(str(src), str(dst))

    def run_phases(self, plan: Sequence[PlannedPhase], *, seed: int, out_dir: Path,
                   progress_factory=None) -> tuple[dict[str, list[EpisodeResult]],
                                                   dict[str, float]]:
        """
        Run every phase of `plan` on one graph start, recorded as one bag `experiment`.

        Returns ({run name: episodes}, {run name: seconds}): a phase's seconds run from
        the previous phase's last episode (the first: from the start, start-up included)
        to its own last episode. A phase's progress bar opens at its first episode.
        """
        from .graph import GraphPhase, run_graph_phases

        phases = [GraphPhase(p.run_name, p.phase, Path(p.file), seed, p.knowledge_out,
                             p.knowledge_in) for p in plan]
        totals = {p.run_name: len(p.scenarios) for p in plan}
        t0 = time.monotonic()
        marks = {'last': t0}
        times: dict[str, float] = {}
        bar: dict = {}

        def progress(name: str, res: EpisodeResult) -> None:
            if progress_factory is not None and bar.get('name') != name:
                bar.get('close', lambda: None)()
                bar['update'], bar['close'] = progress_factory(name, totals[name])
                bar['name'] = name
            if name not in times:
                marks[name] = marks['last']
            now = time.monotonic()
            times[name] = now - marks[name]
            marks['last'] = now
            if bar.get('update') is not None:
                bar['update'](res)

        kwargs = {k: v for k, v in self.graph_kwargs.items() if k in self._PHASES_KWARGS}
        if self.env is not None:
            kwargs['env'] = self.env
        run_dir = Path(out_dir) / 'graph' / 'experiment'
        try:
            got = run_graph_phases(phases, out_dir=run_dir, bag=True, params=self.params,
                                   run_name='experiment', progress=progress, **kwargs)
        finally:
            bar.get('close', lambda: None)()
        self._gather_bag(run_dir, 'experiment')
        return got, times


@dataclass(frozen=True)
class PlannedPhase:
    """One phase of run_experiment's plan: what it solves, from which knowledge, into which."""

    phase: str
    scenarios: Sequence[Scenario]
    file: Path
    knowledge_in: Path | None
    knowledge_out: Path
    test_set: str | None
    run_name: str


def make_engine(name: str, **kwargs):
    if name == 'inprocess':
        return InprocessEngine(kwargs.get('params'), bool(kwargs.get('fork_phases', False)))
    if name == 'graph':
        return GraphEngine(**kwargs)
    raise ExperimentError(f"unknown engine {name!r} (choose {', '.join(ENGINES)})")


# ---------------------------------------------------------------------------
# runs


@dataclass
class RunOutput:
    """What a run or an experiment produced."""

    episodes: list[EpisodeResult]
    out_dir: Path
    files: dict[str, Path] = field(default_factory=dict)
    phase_times: dict[str, float] = field(default_factory=dict)
    wall_time_s: float = 0.0


#: where graph runs record their bags: bags/<output folder name>/<phase>/ (relative to the
#: working directory)
BAGS_ROOT = Path('bags')


def run_file(scenarios_file: str | Path, engine, *, seed: int, out_dir: Path,
             knowledge: Path | None = None, bag: bool = False,
             progress_factory: Callable[[str, int],
                                        tuple[Progress, Callable[[], None]]] | None = None
             ) -> RunOutput:
    """`artplan run`: one robot solves the file's scenarios in file order (phase 'run')."""
    scenarios_file = Path(scenarios_file)
    scenarios = read_scenarios(scenarios_file)
    knowledge_in = knowledge if knowledge is not None and knowledge.exists() else None
    if bag and engine.name == 'graph':
        engine.bag_dir = BAGS_ROOT / out_dir.name
    t0 = time.monotonic()
    progress, close = (progress_factory('run', len(scenarios)) if progress_factory
                       else (None, lambda: None))
    try:
        episodes = engine.run_phase(scenarios, scenarios_file, seed=seed, phase='run',
                                    out_dir=out_dir, knowledge_in=knowledge_in,
                                    knowledge_out=knowledge, bag=bag, progress=progress)
    finally:
        close()
    wall = time.monotonic() - t0
    files = {'knowledge': knowledge} if knowledge is not None and knowledge.exists() else {}
    if bag and engine.name == 'graph':
        files['bags'] = engine.bag_dir
    return RunOutput(list(episodes), out_dir, files, {'run': wall}, wall)


def default_test_files(data_dir: Path | None = None) -> list[tuple[str, Path]]:
    """Return the test sets of a default experiment: [("random", <data>/random.yaml)]."""
    data_dir = Path(data_dir) if data_dir is not None else scenarios_dir()
    return [('random', data_dir / 'random.yaml')]


def choose_test_sets(files: Sequence[str | Path] | None, random_sets: int, out_dir: Path,
                     data_dir: Path | None = None) -> list[tuple[str, Path]]:
    """
    Return the (name, file) test sets of an experiment.

    `files` (`--test FILE`, in order) replace the default random set; a set's
    name is its file's stem, made unique with -2, -3, ... `random_sets` K adds
    the K generated sets of core.generator.random_set_seeds(K) (generator seeds
    1000 .. 1000 + K - 1), written to <out_dir>/scenarios/random-s<seed>.yaml.
    Each file is read here, so a bad one fails before any phase runs.
    """
    chosen = ([Path(f) for f in files] if files else
              [p for _, p in default_test_files(data_dir)])
    out: list[tuple[str, Path]] = []
    for path in chosen:
        read_scenarios(path)
        out.append((path.stem, path))
    if random_sets:
        from .core.generator import random_set_seeds, random_set_text

        scen_dir = Path(out_dir) / 'scenarios'
        scen_dir.mkdir(parents=True, exist_ok=True)
        for seed in random_set_seeds(random_sets):
            path = scen_dir / f'random-s{seed}.yaml'
            path.write_text(random_set_text(seed), encoding='utf-8')
            out.append((path.stem, path))
    seen: dict[str, int] = {}
    unique = []
    for name, path in out:
        seen[name] = seen.get(name, 0) + 1
        unique.append((name if seen[name] == 1 else f'{name}-{seen[name]}', path))
    return unique


def _label(episodes: Sequence[EpisodeResult], seed: int, test_set: str | None) -> None:
    """Every episode says which seed ran it and which test set it belongs to (None: training)."""
    for ep in episodes:
        ep.extra['seed'] = int(seed)
        ep.extra['test_set'] = test_set


def run_experiment(engine, *, seed: int, out_dir: Path, data_dir: Path | None = None,
                   progress_factory=None, initiation: bool = True,
                   tests: Sequence[tuple[str, Path]] | None = None,
                   bag_dir: Path | None = None) -> RunOutput:
    """
    Run the three phases of section 4; writes scenario orders and knowledge files under out_dir.

    With `initiation` (the paper's protocol) each training run starts from a network that
    CCS initiated with the most distinctive training structures (knowledge/initiated.json);
    without it, from an empty network (the order-invariance check's control).
    `tests`: the (name, file) test sets (default: the embedded random set); each
    runs as one `test` phase starting from the random-order run's knowledge.
    `bag_dir`: where graph bags go (default bags/<out_dir name>).
    """
    data_dir = Path(data_dir) if data_dir is not None else scenarios_dir()
    training_file = data_dir / 'training.yaml'
    training = read_scenarios(training_file)
    tests = list(tests) if tests is not None else default_test_files(data_dir)
    test_scenarios = [(name, file, read_scenarios(file)) for name, file in tests]
    order = random_order(len(training), seed)
    shuffled = [training[i] for i in order]
    scen_dir, kn_dir = out_dir / 'scenarios', out_dir / 'knowledge'
    scen_dir.mkdir(parents=True, exist_ok=True)
    kn_dir.mkdir(parents=True, exist_ok=True)
    shuffled_file = scen_dir / 'train-random.yaml'
    shuffled_file.write_text(dump_scenarios(
        shuffled, header=f'{training_file.name} in the random order of seed {seed} '
                         f'(random.Random({seed}).shuffle)'), encoding='utf-8')
    initiated = (initiate_knowledge(training, kn_dir / 'initiated.json', engine.core_params())
                 if initiation else None)
    plan = [
        PlannedPhase('train-organized', training, training_file, initiated,
                     kn_dir / 'organized.json', None, 'train-organized'),
        PlannedPhase('train-random', shuffled, shuffled_file, initiated, kn_dir / 'random.json',
                     None, 'train-random'),
    ]
    experienced = {}
    for j, (name, file, scenarios) in enumerate(test_scenarios):
        k_out = kn_dir / ('experienced.json' if j == 0 else f'experienced-{name}.json')
        experienced[name] = k_out
        plan.append(PlannedPhase('test', scenarios, file, kn_dir / TEST_KNOWLEDGE, k_out, name,
                                 'test' if j == 0 else f'test-{name}'))
    if hasattr(engine, 'know_shortest'):              # every phase's lengths, kept ones read
        engine.know_shortest([s for p in plan for s in p.scenarios])
    episodes: list[EpisodeResult] = []
    times: dict[str, float] = {}
    t_all = time.monotonic()
    if engine.name == 'graph':
        engine.bag_dir = Path(bag_dir) if bag_dir is not None else BAGS_ROOT / out_dir.name
    if (getattr(engine, 'one_graph', False)            # every phase on one graph start
            or getattr(engine, 'forks', lambda _: False)(plan)):   # or beside each other
        by_name, times = engine.run_phases(plan, seed=seed, out_dir=out_dir,
                                           progress_factory=progress_factory)
        for p in plan:
            _label(by_name[p.run_name], seed, p.test_set)
            episodes += by_name[p.run_name]
        plan_left: list[PlannedPhase] = []
    else:
        plan_left = plan
    for p in plan_left:
        t0 = time.monotonic()
        progress, close = (progress_factory(p.run_name, len(p.scenarios)) if progress_factory
                           else (None, lambda: None))
        try:
            results = engine.run_phase(p.scenarios, p.file, seed=seed, phase=p.phase,
                                       out_dir=out_dir / 'graph' / p.run_name
                                       if engine.name == 'graph' else out_dir,
                                       knowledge_in=p.knowledge_in, knowledge_out=p.knowledge_out,
                                       bag=engine.name == 'graph', progress=progress,
                                       run_name=p.run_name)
        finally:
            close()
        _label(results, seed, p.test_set)
        episodes += results
        times[p.run_name] = times.get(p.run_name, 0.0) + time.monotonic() - t0
    files = {'scenarios_random_order': shuffled_file,
             'knowledge_initiated': kn_dir / 'initiated.json',
             'knowledge_organized': kn_dir / 'organized.json',
             'knowledge_random': kn_dir / 'random.json'}
    for j, (name, k_out) in enumerate(experienced.items()):
        files['knowledge_experienced' if j == 0 else f'knowledge_experienced_{name}'] = k_out
    if engine.name == 'graph':
        files['bags'] = engine.bag_dir
    files = {k: v for k, v in files.items() if v.exists()}
    return RunOutput(episodes, out_dir, files, times, time.monotonic() - t_all)


@dataclass
class SeedsOutput:
    """What run_experiments produced: one RunOutput per seed, in the order given."""

    runs: dict[int, RunOutput]
    out_dir: Path
    tests: list[tuple[str, Path]]
    wall_time_s: float = 0.0

    @property
    def episodes(self) -> list[EpisodeResult]:
        return [e for run in self.runs.values() for e in run.episodes]


def run_experiments(engine, seeds: Sequence[int], *, out_dir: Path, data_dir: Path | None = None,
                    tests: Sequence[tuple[str, Path]] | None = None,
                    progress_factory=None, on_seed: Callable[[int, RunOutput], None] | None = None,
                    initiation: bool = True) -> SeedsOutput:
    """
    Run the protocol once per seed (run_experiment into <out_dir>/seed-<n>/), the same test sets.

    Each seed seeds its planners and its random training order; graph bags go
    to bags/<out_dir name>/seed-<n>/. `on_seed(seed, output)` is called after
    each seed (the CLI writes that seed's files there).
    """
    if not seeds:
        raise ExperimentError('--seeds: no seed given')
    if len(set(seeds)) != len(seeds):
        raise ExperimentError(f"--seeds: a seed is repeated ({', '.join(map(str, seeds))})")
    data_dir = Path(data_dir) if data_dir is not None else scenarios_dir()
    tests = list(tests) if tests is not None else default_test_files(data_dir)
    t0 = time.monotonic()
    runs: dict[int, RunOutput] = {}
    for seed in seeds:
        sub = Path(out_dir) / f'seed-{seed}'
        pf = None
        if progress_factory is not None:
            def seed_progress(phase, total, _seed=seed):
                return progress_factory(f'seed {_seed} {phase}', total)
            pf = seed_progress
        runs[seed] = run_experiment(engine, seed=seed, out_dir=sub, data_dir=data_dir,
                                    progress_factory=pf, tests=tests, initiation=initiation,
                                    bag_dir=BAGS_ROOT / Path(out_dir).name / sub.name)
        if on_seed is not None:
            on_seed(seed, runs[seed])
    return SeedsOutput(runs, Path(out_dir), tests, time.monotonic() - t0)
