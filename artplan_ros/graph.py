# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
run_graph: run a scenario file over the node graph (separate processes over Fast DDS).

This is the `graph` engine of the CLI: it writes a parameter file for the run,
starts `bringup` (which starts world, vision, planner, recognizer and, with
`bag=True`, the recorder as separate processes), follows the planner's results
file (one JSON line per episode, the full EpisodeResult including `extra`),
and returns the episodes once the planner has finished the file and bringup has
stopped every node. Nothing here runs an algorithm: the nodes call the core in
the order of engine.run_episode, so a seed gives the in-process engine's episodes.
run_graph_phases runs several phases (the experiment's) on one graph start: the
world gets every phase's file, the planner a schedule, and the recognizer's
knowledge is switched between phases (nodes/schedule.py).

Each run is isolated (docs/architecture.md, "Runs"): it gets a run id, its nodes
live under `/artplan/<run id>` (unless a namespace is given) and every node gets
`run_id`, so two runs on one machine and one domain cannot hear each other. A
run is failed only when data are missing: a node killed at the stop after the
last episode is a warning; knowledge that was not saved (the file's episode
count is short) is `KnowledgeNotSaved`, naming the file, the error and the
fallback `<out>/knowledge.unsaved.json`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
import json
import os
from pathlib import Path
import re
import secrets
import signal
import subprocess
import sys
import time
from typing import Callable, Sequence

from artplan_ros.core.types import EpisodeResult
from artplan_ros.launch_file import default_launch_file, read_launch
import yaml

#: the launch file's node names (launch/artplan.launch.yaml: the graph's shape, written once)
NODE_SECTIONS = tuple(spec.name for spec in read_launch(default_launch_file()))
#: the nodes that take the run id
RUN_NODES = ('world', 'vision', 'planner', 'recognizer')
#: the parent namespace of every run's nodes: /artplan/<run id>/...
RUNS_NS = '/artplan'
NODE_SECTIONS += ('live',)      # bringup's --live extra (not in the launch file)
_RESULT_FIELDS = {f.name for f in fields(EpisodeResult)} - {'extra'}


class GraphError(RuntimeError):
    """The graph run failed; the message names the node and quotes its log."""


def new_run_id() -> str:
    """Return a run id that is also a valid ROS name token: run_<pid>_<6 hex digits>."""
    return f'run_{os.getpid()}_{secrets.token_hex(3)}'


def run_namespace(run_id: str) -> str:
    return f'{RUNS_NS}/{run_id}'


def result_from_dict(d: dict) -> EpisodeResult:
    """Convert a results-file line to an EpisodeResult (unknown keys go to `extra`)."""
    kw = {k: v for k, v in d.items() if k in _RESULT_FIELDS}
    extra = {k: v for k, v in d.items() if k not in _RESULT_FIELDS}
    return EpisodeResult(**kw, extra=extra)


def write_params_file(path: Path, common: dict, per_node: dict[str, dict]) -> Path:
    """Return a ROS parameter YAML for any namespace (`/**:` and `/**/<node>:` keys)."""
    doc = {}
    if common:
        doc['/**'] = {'ros__parameters': dict(common)}
    for node, values in per_node.items():
        if values:
            doc[f'/**/{node}'] = {'ros__parameters': dict(values)}

    class NoAliases(yaml.SafeDumper):       # rcl's YAML parser refuses anchors/aliases
        def ignore_aliases(self, data):
            return True
    path.write_text(yaml.dump(doc, Dumper=NoAliases, sort_keys=True), encoding='utf-8')
    return path


def split_params(params: dict | None) -> tuple[dict, dict[str, dict]]:
    """{'planner': {...}, 'vision': {...}, 'rho': 0.8} -> (common, per node)."""
    common: dict = {}
    per_node: dict[str, dict] = {}
    for k, v in (params or {}).items():
        if k in NODE_SECTIONS and isinstance(v, dict):
            per_node.setdefault(k, {}).update(v)
        elif k == 'recognizer_params' and isinstance(v, dict):
            per_node.setdefault('recognizer', {}).update(v)
        else:
            common[k] = v
    for sec in per_node.values():          # ROS parameters: no None, tuples as lists
        for k, v in list(sec.items()):
            if v is None:
                del sec[k]
            elif isinstance(v, tuple):
                sec[k] = list(v)
    return common, per_node


def _tail(path: Path, lines: int = 15) -> str:
    try:
        text = path.read_text(encoding='utf-8', errors='replace').splitlines()
    except OSError:
        return ''
    return '\n'.join(text[-lines:])


def run_graph(scenarios_file, *, seed: int, out_dir, phase: str = 'run', start_index: int = 0,
              knowledge=None, bag: bool = False, params: dict | None = None,
              namespace: str | None = None, domain_id: int | None = None, timeout: float = 600.0,
              run_name: str | None = None, env: dict | None = None,
              progress: Callable[[EpisodeResult], None] | None = None,
              params_file=None, run_id: str | None = None, strict: bool = False,
              respawn: str = '', live_port: int | None = None,
              live_process: bool = False) -> list[EpisodeResult]:
    """
    Run `scenarios_file` over the node graph; the per-episode results in order.

    `params`: node parameters, either per node ({'planner': {...}, 'vision': {...},
    'recognizer': {...}}) or flat (given to every node). `knowledge`: the
    recognizer's knowledge file (loaded if it exists, saved after each episode).
    `bag`: also record out_dir/bags/<run_name>/. `timeout` bounds the whole run.
    `namespace`: default `/artplan/<run id>`. `strict`: unknown parameter names are errors.
    `respawn`: comma-separated nodes bringup starts again when they die. `live_port`: also
    serve the graph to Foxglove on ws://localhost:<live_port> (the live node, composed into the
    world's process; `live_process`: as a process of its own).
    Raises GraphError naming the failing node and quoting its log, KnowledgeNotSaved
    when the knowledge file does not hold the run's episodes.
    """
    from artplan_ros.core.persistence import FALLBACK_NAME
    from artplan_ros.core.scenarios import load_scenarios

    run_id = run_id or new_run_id()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    results_file = out / 'graph-results.jsonl'
    results_file.unlink(missing_ok=True)
    common, per_node = _node_params(params, run_id)
    planner = per_node['planner']
    planner.update(
        seed=int(seed if seed is not None else -1),
        phase=phase,
        start_index=int(start_index),
        results_file=str(results_file.resolve()),
    )
    fallback = out.resolve() / FALLBACK_NAME
    fallback.unlink(missing_ok=True)
    knowledge_before = _episodes_in(knowledge)
    if knowledge is not None:
        per_node['recognizer'].update(knowledge_file=str(Path(knowledge).resolve()),
                                      knowledge_fallback=str(fallback))
    stop_at = int(per_node['planner'].get('stop_index', -1))
    n_scen = len(load_scenarios(scenarios_file))
    expected = (min(stop_at, n_scen) if stop_at >= 0 else n_scen) - int(start_index)
    got = _run_bringup(
        str(Path(scenarios_file).resolve()), out, common, per_node, [(phase, results_file)],
        expected={phase: expected}, bag=bag,
        run_name=run_name or f"{phase}-{time.strftime('%Y%m%d-%H%M%S')}",
        namespace=namespace or run_namespace(run_id), run_id=run_id, domain_id=domain_id,
        timeout=timeout, env=env, params_file=params_file, strict=strict, respawn=respawn,
        live_port=live_port, live_process=live_process,
        progress=None if progress is None else (lambda _name, res: progress(res)))
    if knowledge is not None:
        before = _episodes_loaded(out / 'logs', Path(knowledge), knowledge_before)
        _check_saved(Path(knowledge), before + len(got[phase]), fallback, out / 'logs',
                     run=(run_id, len(got[phase])))
    return got[phase]


@dataclass(frozen=True)
class GraphPhase:
    """
    One phase of run_graph_phases: a scenario file solved by a fresh robot from a knowledge.

    `knowledge`: the phase's knowledge file (saved after each commit; an old file of that
    name is replaced, as a phase run of its own replaces it); `knowledge_from`: the
    experience it starts from (None: a fresh one from the parameters).
    """

    name: str
    phase: str
    scenarios_file: Path
    seed: int
    knowledge: Path | None = None
    knowledge_from: Path | None = None


def run_graph_phases(phases: Sequence[GraphPhase], *, out_dir, bag: bool = False,
                     params: dict | None = None, namespace: str | None = None,
                     domain_id: int | None = None, timeout: float = 900.0,
                     run_name: str = 'experiment', env: dict | None = None,
                     progress: Callable[[str, EpisodeResult], None] | None = None,
                     params_file=None, run_id: str | None = None,
                     strict: bool = False) -> dict[str, list[EpisodeResult]]:
    """
    Run several phases on one graph start; {phase name: its episodes in order}.

    The graph starts once: the world gets every phase's scenario file (their indices
    follow one another), the planner the schedule (nodes/schedule.py), and between
    phases the recognizer is switched to the phase's knowledge by its
    `switch_knowledge` service. Each phase's episodes are those of run_graph on its
    file with its seed and knowledge (indices within the phase). `progress(name,
    result)` is called per episode. Errors as run_graph's.
    """
    from artplan_ros.core.persistence import check_not_locked, FALLBACK_NAME
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.nodes.schedule import PhaseSpec, write_schedule

    if not phases:
        raise GraphError('run_graph_phases: no phase given')
    if len({p.name for p in phases}) != len(phases):
        raise GraphError('run_graph_phases: phase names must be unique')
    run_id = run_id or new_run_id()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    common, per_node = _node_params(params, run_id)
    files, specs, follow, expected = [], [], [], {}
    start = 0
    for ph in phases:
        path = Path(ph.scenarios_file).resolve()
        if os.pathsep in str(path):
            raise GraphError(f'{path}: a scenario file path with {os.pathsep!r} cannot be '
                             'given to the world with others')
        n = len(load_scenarios(path))
        results_file = out / f'graph-results-{ph.name}.jsonl'
        results_file.unlink(missing_ok=True)
        kn = Path(ph.knowledge).resolve() if ph.knowledge is not None else None
        src = Path(ph.knowledge_from).resolve() if ph.knowledge_from is not None else None
        if kn is not None and kn != src:
            kn.parent.mkdir(parents=True, exist_ok=True)
            check_not_locked(kn)            # KnowledgeInUse: another run works on it
            kn.unlink(missing_ok=True)      # the phase starts from knowledge_from, as alone
        specs.append(PhaseSpec(ph.name, ph.phase, start, start + n, int(ph.seed),
                               str(kn or ''), str(src or ''), str(results_file.resolve())))
        files.append(str(path))
        follow.append((ph.name, results_file))
        expected[ph.name] = n
        start += n
    schedule = write_schedule(out / 'graph-schedule.json', specs)
    fallback = out.resolve() / FALLBACK_NAME
    fallback.unlink(missing_ok=True)
    per_node['planner'].update(schedule_file=str(schedule.resolve()), phase=phases[0].phase,
                               seed=int(phases[0].seed))
    per_node['recognizer'].update(knowledge_fallback=str(fallback))
    got = _run_bringup(
        os.pathsep.join(files), out, common, per_node, follow, expected=expected, bag=bag,
        run_name=run_name, namespace=namespace or run_namespace(run_id), run_id=run_id,
        domain_id=domain_id, timeout=timeout, env=env, params_file=params_file,
        strict=strict, respawn='', live_port=None, live_process=False, progress=progress)
    # every phase's file holds its start's episodes and its own (the start: its
    # knowledge_from as it ended, since in a schedule it is done before the phase begins)
    for ph, spec in zip(phases, specs):
        if spec.knowledge_file:
            before = (_episodes_in(spec.knowledge_from) if spec.knowledge_from
                      and spec.knowledge_from != spec.knowledge_file else 0)
            _check_saved(Path(spec.knowledge_file), before + len(got[ph.name]), fallback,
                         out / 'logs')
    return got


def _node_params(params: dict | None, run_id: str) -> tuple[dict, dict[str, dict]]:
    """Return (common, per node) parameters of a run: the caller's, node keys to their nodes."""
    from artplan_ros.nodes.params_file import declared

    common, per_node = split_params(params)
    known = declared()
    for node in NODE_SECTIONS:         # node-specific keys: they win over the base file's
        mine = {k: v for k, v in common.items() if k in known.get(node, ())}
        per_node[node] = {**mine, **per_node.get(node, {})}
    # a flat key no node declares stays under /** (bringup warns about it, naming the closest name)
    common = {k: v for k, v in common.items() if not any(k in names for names in known.values())}
    for node in RUN_NODES:
        per_node[node]['run_id'] = run_id
    return common, per_node


def _run_bringup(scenario_file: str, out: Path, common: dict, per_node: dict[str, dict],
                 follow: list[tuple[str, Path]], *, expected: dict[str, int], bag: bool,
                 run_name: str, namespace: str, run_id: str, domain_id: int | None,
                 timeout: float, env: dict | None, params_file, strict: bool, respawn: str,
                 live_port: int | None, live_process: bool,
                 progress: Callable[[str, EpisodeResult], None] | None
                 ) -> dict[str, list[EpisodeResult]]:
    """
    Start bringup with the run's parameters and follow the planner's results files.

    `follow`: (name, results file) in the order the planner writes them; returns
    {name: episodes}. Raises GraphError (or KnowledgeInUse) when bringup failed or an
    episode is missing.
    """
    from artplan_ros.nodes.bringup import EXIT_KILLED_AT_STOP

    logs = out / 'logs'
    run_params = write_params_file(out / 'graph-params.yaml', common, per_node)
    # the graph's shape is the launch file's (bringup reads it); the run adds its parameters
    cmd = [sys.executable, '-m', 'artplan_ros.nodes.bringup', '--log-dir', str(logs),
           f'scenario_file:={scenario_file}']
    if params_file:
        cmd += ['--params-file', str(params_file)]
    cmd += ['--params-file', str(run_params)]
    cmd += ['--namespace', namespace]
    if strict:
        cmd += ['--strict']
    if respawn:
        cmd += ['--respawn', respawn]
    if domain_id is not None:
        cmd += ['--domain-id', str(int(domain_id))]
    if live_port is not None:
        cmd += ['--live', '--live-port', str(int(live_port))]
        if live_process:
            cmd += ['--live-process']
    if bag:
        cmd += ['--record', '--bag-dir', str((out / 'bags').resolve()), '--run-name', run_name]
    run_env = dict(os.environ if env is None else env)
    run_env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    logs.mkdir(parents=True, exist_ok=True)
    print(f'artplan: graph run {run_id}: nodes in namespace {namespace} '
          f"(ROS_DOMAIN_ID {run_env.get('ROS_DOMAIN_ID', '0')})", file=sys.stderr, flush=True)
    with open(logs / 'bringup.log', 'ab') as blog:
        proc = subprocess.Popen(cmd, env=run_env, stdout=blog, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)
    results: dict[str, list[EpisodeResult]] = {name: [] for name, _ in follow}
    seen: dict[str, set[int]] = {name: set() for name, _ in follow}
    offsets = {name: 0 for name, _ in follow}
    deadline = time.monotonic() + timeout

    def drain() -> None:
        for name, path in follow:
            if not path.exists():
                return                 # the planner writes the files in order
            with path.open('rb') as fh:
                fh.seek(offsets[name])
                chunk = fh.read()
            end = chunk.rfind(b'\n') + 1
            for line in chunk[:end].splitlines():
                if line.strip():
                    res = result_from_dict(json.loads(line))
                    if res.index in seen[name]:  # a restarted planner's restored row
                        continue
                    seen[name].add(res.index)
                    results[name].append(res)
                    if progress is not None:
                        progress(name, res)
            offsets[name] += end

    try:
        while proc.poll() is None:
            if time.monotonic() > deadline:
                done = sum(map(len, results.values()))
                raise GraphError(f'graph run timed out after {timeout:.0f} s '
                                 f'({done} episodes done); logs in {logs}')
            time.sleep(0.05)
            drain()
        drain()
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
    hung = list(dict.fromkeys(re.findall(
        r"node '(\w+)' did not stop", _tail(logs / 'bringup.log', 40))))
    short = [(name, len(results[name]), n) for name, n in expected.items()
             if len(results[name]) < n]
    if (
        proc.returncode not in (0, EXIT_KILLED_AT_STOP)
        or short
        or (bag and 'recorder' in hung)
    ):
        in_use = [line for line in _tail(logs / 'recognizer.log', 20).splitlines()
                  if 'the knowledge file is in use by' in line]
        if in_use:          # another run started on the file at the same instant: its lock won
            from artplan_ros.core.persistence import KnowledgeInUse
            why = re.split(r'error: |switch_knowledge: ', in_use[-1], maxsplit=1)[-1]
            raise KnowledgeInUse(why.strip())
        detail = _tail(logs / 'bringup.log')
        for name in NODE_SECTIONS:
            t = _tail(logs / f'{name}.log', 8)
            if t and ('error' in t.lower() or 'traceback' in t.lower()):
                detail += f'\n--- {name}.log ---\n{t}'
        missing = ''
        if short:
            got = sum(n for _, n, _ in short)
            want = sum(n for _, _, n in short)
            missing = f', {got} of {want} episodes'
            if len(expected) > 1:
                missing += ' (' + ', '.join(f'{name} {g} of {n}' for name, g, n in short) + ')'
        if bag and 'recorder' in hung:
            missing += ', the recorder was killed at the stop: the bag may be incomplete'
        raise GraphError(
            f'graph run failed (bringup exit code {proc.returncode}{missing}); logs in '
            f'{logs}\n{detail}')
    if proc.returncode == EXIT_KILLED_AT_STOP:
        names = ', '.join(f"'{n}'" for n in hung) or 'a node'
        print(f'artplan: warning: node {names} did not stop after the last episode and was '
              f'killed; '
              f"the run's data are complete (logs in {logs})", file=sys.stderr, flush=True)
    return results


def _episodes_in(knowledge) -> int:
    """Return the episodes counted in the knowledge file (0 if absent or unreadable)."""
    from artplan_ros.core.persistence import KnowledgeFileError, load_state

    if knowledge is None or not Path(knowledge).exists():
        return 0
    try:
        return int(load_state(knowledge)['episodes'])
    except KnowledgeFileError:
        return 0


def _committed_in(knowledge: Path, run_id: str) -> int:
    """Return the episodes the knowledge file's ledger holds as committed by `run_id`."""
    from artplan_ros.core.persistence import KnowledgeFileError, load_state

    try:
        streams = load_state(knowledge).get('runs', {}).get(run_id, {})
    except KnowledgeFileError:
        return 0
    return sum(len(stream.get('committed', ())) for stream in streams.values())


def _episodes_loaded(logs: Path, knowledge: Path, default: int) -> int:
    """
    Return the episodes the recognizer found in `knowledge` at its first start (its log).

    Read from the log, not from the file before the start: a run that another run's end let
    in (two started at once on one file) loads what that run saved. A respawned recognizer's
    later lines count what this run saved; `default` where the log says nothing.
    """
    try:
        with open(logs / 'recognizer.log', encoding='utf-8', errors='replace') as f:
            text = f.read(1 << 16)       # the start's lines
    except OSError:
        return default
    found = re.search(rf'(?:loaded knowledge from|no knowledge in) '
                      rf'{re.escape(str(knowledge.resolve()))}(?: yet)?: '
                      r'\d+ classes, \d+ plans, (\d+) episodes', text)
    return int(found.group(1)) if found else default


_THROTTLE_TAIL = re.compile(r' \(\d+ more like it in the last \d+ s\)$')


def _check_saved(knowledge: Path, expected: int, fallback: Path, logs: Path,
                 run: tuple[str, int] | None = None) -> None:
    """
    Raise KnowledgeNotSaved unless the knowledge file counts `expected` episodes.

    `run` (run id, episodes it reported): a file that counts more is also saved when its
    ledger holds that many committed episodes of the run: another run on the file, let in
    once this run's recognizer let go of it, has added its own before this check.
    """
    from artplan_ros.core.persistence import KnowledgeNotSaved

    got = _episodes_in(knowledge)
    if got == expected or (run is not None and got > expected
                           and _committed_in(knowledge, run[0]) >= run[1]):
        return
    why = ''
    for line in _tail(logs / 'recognizer.log', 400).splitlines():
        if 'knowledge not saved: ' in line:
            why = _THROTTLE_TAIL.sub('', line.split('knowledge not saved: ', 1)[1].strip())
    if not why:
        kept = f'kept in {fallback}' if fallback.exists() else 'no fallback was written'
        why = f'{knowledge}: it holds {got} episodes, the run committed {expected}; {kept}'
    raise KnowledgeNotSaved(f'knowledge not saved: {why}')
