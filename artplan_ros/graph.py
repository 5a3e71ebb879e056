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

Each run is isolated (docs/architecture.md, "Runs"): it gets a run id, its nodes
live under `/artplan/<run id>` (unless a namespace is given) and every node gets
`run_id`, so two runs on one machine and one domain cannot hear each other. A
run is failed only when data are missing: a node killed at the stop after the
last episode is a warning; knowledge that was not saved (the file's episode
count is short) is `KnowledgeNotSaved`, naming the file, the error and the
fallback `<out>/knowledge.unsaved.json`.
"""

from __future__ import annotations

from dataclasses import fields
import json
import os
from pathlib import Path
import re
import secrets
import signal
import subprocess
import sys
import time
from typing import Callable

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
              respawn: str = '', live_port: int | None = None) -> list[EpisodeResult]:
    """
    Run `scenarios_file` over the node graph; the per-episode results in order.

    `params`: node parameters, either per node ({'planner': {...}, 'vision': {...},
    'recognizer': {...}}) or flat (given to every node). `knowledge`: the
    recognizer's knowledge file (loaded if it exists, saved after each episode).
    `bag`: also record out_dir/bags/<run_name>/. `timeout` bounds the whole run.
    `namespace`: default `/artplan/<run id>`. `strict`: unknown parameter names are errors.
    `respawn`: comma-separated nodes bringup starts again when they die. `live_port`: also
    serve the graph to Foxglove on ws://localhost:<live_port> (the live node).
    Raises GraphError naming the failing node and quoting its log, KnowledgeNotSaved
    when the knowledge file does not hold the run's episodes.
    """
    from artplan_ros.core.persistence import FALLBACK_NAME
    from artplan_ros.core.scenarios import load_scenarios
    from artplan_ros.nodes.bringup import EXIT_KILLED_AT_STOP
    from artplan_ros.nodes.params_file import declared

    run_id = run_id or new_run_id()
    if not namespace:
        namespace = run_namespace(run_id)

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    logs = out / 'logs'
    results_file = out / 'graph-results.jsonl'
    if results_file.exists():
        results_file.unlink()
    common, per_node = split_params(params)
    known = declared()
    for node in NODE_SECTIONS:         # node-specific keys: they win over the base file's
        mine = {k: v for k, v in common.items() if k in known.get(node, ())}
        per_node[node] = {**mine, **per_node.get(node, {})}
    # a flat key no node declares stays under /** (bringup warns about it, naming the closest name)
    common = {k: v for k, v in common.items() if not any(k in names for names in known.values())}
    for node in RUN_NODES:
        per_node[node]['run_id'] = run_id
    planner = per_node.setdefault('planner', {})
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
    run_params = write_params_file(out / 'graph-params.yaml', common, per_node)

    # the graph's shape is the launch file's (bringup reads it); the run adds its parameters
    cmd = [sys.executable, '-m', 'artplan_ros.nodes.bringup', '--log-dir', str(logs),
           f'scenario_file:={Path(scenarios_file).resolve()}']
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
    if bag:
        cmd += ['--record', '--bag-dir', str((out / 'bags').resolve()),
                '--run-name', run_name or f"{phase}-{time.strftime('%Y%m%d-%H%M%S')}"]
    run_env = dict(os.environ if env is None else env)
    run_env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    logs.mkdir(parents=True, exist_ok=True)
    print(f'artplan: graph run {run_id}: nodes in namespace {namespace} '
          f"(ROS_DOMAIN_ID {run_env.get('ROS_DOMAIN_ID', '0')})", file=sys.stderr, flush=True)
    with open(logs / 'bringup.log', 'ab') as blog:
        proc = subprocess.Popen(cmd, env=run_env, stdout=blog, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)
    results: list[EpisodeResult] = []
    seen: set[int] = set()
    offset = 0
    deadline = time.monotonic() + timeout

    def drain() -> None:
        nonlocal offset
        if not results_file.exists():
            return
        with results_file.open('rb') as fh:
            fh.seek(offset)
            chunk = fh.read()
        end = chunk.rfind(b'\n') + 1
        for line in chunk[:end].splitlines():
            if line.strip():
                res = result_from_dict(json.loads(line))
                if res.index in seen:      # a restarted planner's restored row: one per scenario
                    continue
                seen.add(res.index)
                results.append(res)
                if progress is not None:
                    progress(res)
        offset += end

    try:
        while proc.poll() is None:
            if time.monotonic() > deadline:
                raise GraphError(f'graph run timed out after {timeout:.0f} s '
                                 f'({len(results)} episodes done); logs in {logs}')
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
    if (
        proc.returncode not in (0, EXIT_KILLED_AT_STOP)
        or len(results) < expected
        or (bag and 'recorder' in hung)
    ):
        in_use = [line for line in _tail(logs / 'recognizer.log', 20).splitlines()
                  if 'the knowledge file is in use by' in line]
        if in_use:          # another run started on the file at the same instant: its lock won
            from artplan_ros.core.persistence import KnowledgeInUse
            raise KnowledgeInUse(in_use[-1].split('error: ', 1)[-1].strip())
        detail = _tail(logs / 'bringup.log')
        for name in NODE_SECTIONS:
            t = _tail(logs / f'{name}.log', 8)
            if t and ('error' in t.lower() or 'traceback' in t.lower()):
                detail += f'\n--- {name}.log ---\n{t}'
        missing = f', {len(results)} of {expected} episodes' if len(results) < expected else ''
        if bag and 'recorder' in hung:
            missing += ', the recorder was killed at the stop: the bag may be incomplete'
        raise GraphError(
            f'graph run failed (bringup exit code {proc.returncode}{missing}); logs in '
            f'{logs}\n{detail}')
    if knowledge is not None:
        _check_saved(Path(knowledge), knowledge_before + len(results), fallback, logs)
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


_THROTTLE_TAIL = re.compile(r' \(\d+ more like it in the last \d+ s\)$')


def _check_saved(knowledge: Path, expected: int, fallback: Path, logs: Path) -> None:
    """Raise KnowledgeNotSaved unless the knowledge file counts `expected` episodes."""
    from artplan_ros.core.persistence import KnowledgeNotSaved

    got = _episodes_in(knowledge)
    if got == expected:
        return
    why = ''
    for line in _tail(logs / 'recognizer.log', 400).splitlines():
        if 'knowledge not saved: ' in line:
            why = _THROTTLE_TAIL.sub('', line.split('knowledge not saved: ', 1)[1].strip())
    if not why:
        kept = f'kept in {fallback}' if fallback.exists() else 'no fallback was written'
        why = f'{knowledge}: it holds {got} episodes, the run committed {expected}; {kept}'
    raise KnowledgeNotSaved(f'knowledge not saved: {why}')
