# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Several phases on one running graph: the planner's `schedule_file`.

`artplan experiment --engine graph` starts the graph once and runs every phase
of section 4 on it (graph.run_graph_phases writes the schedule). The world is
given every phase's scenario file (`scenario_file` a:b:c, the indices follow
one another) and the planner runs, per phase, the index range `start..stop-1`
of the world's list as a fresh robot process lifetime would: the recognizer is
switched to the phase's knowledge file (`switch_knowledge`), the core planner
is new with the phase's seed, and each result row carries the phase and the
index within the phase, written to the phase's results file. So a schedule
gives the episodes of the same phases run one graph start each.

The file (JSON): {"phases": [{"name", "phase", "start", "stop", "seed",
"knowledge_file", "knowledge_from", "results_file"}, ...]}; paths absolute
("" = none). A malformed file stops the planner at start (exit code 2, the
file and the problem named).
"""

from __future__ import annotations

from dataclasses import dataclass
import json
from pathlib import Path

from artplan_ros.errors import StartupError

_FIELDS = {'name': str, 'phase': str, 'start': int, 'stop': int, 'seed': int,
           'knowledge_file': str, 'knowledge_from': str, 'results_file': str}


@dataclass(frozen=True)
class PhaseSpec:
    """One phase of a schedule: the world's index range, seed, knowledge and results files."""

    name: str
    phase: str
    start: int
    stop: int
    seed: int
    knowledge_file: str
    knowledge_from: str
    results_file: str


def write_schedule(path: Path, phases: list[PhaseSpec]) -> Path:
    """Write a schedule file (the planner's `schedule_file`)."""
    doc = {'phases': [{k: getattr(p, k) for k in _FIELDS} for p in phases]}
    Path(path).write_text(json.dumps(doc, indent=1), encoding='utf-8')
    return Path(path)


def read_schedule(path: str) -> list[PhaseSpec]:
    """Return the phases of a schedule file; StartupError naming the file and the problem."""
    try:
        doc = json.loads(Path(path).read_text(encoding='utf-8'))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise StartupError(f'schedule_file {path}: cannot read it ({exc})') from None
    items = doc.get('phases') if isinstance(doc, dict) else None
    if not isinstance(items, list) or not items:
        raise StartupError(f"schedule_file {path}: expected a non-empty list 'phases'")
    out, names, end = [], set(), 0
    for i, item in enumerate(items):
        where = f'schedule_file {path}: phase #{i}'
        if not isinstance(item, dict) or set(item) != set(_FIELDS):
            raise StartupError(f'{where}: expected exactly the keys {sorted(_FIELDS)}')
        for key, kind in _FIELDS.items():
            if not isinstance(item[key], kind) or isinstance(item[key], bool):
                raise StartupError(f'{where}: {key} must be {kind.__name__}, got {item[key]!r}')
        spec = PhaseSpec(**item)
        if not spec.name or spec.name in names:
            raise StartupError(f'{where}: name {spec.name!r} is empty or repeated')
        if not end <= spec.start < spec.stop:
            raise StartupError(f'{where}: the index range {spec.start}..{spec.stop} must be '
                               f'non-empty and start at or after the previous one ({end})')
        if spec.seed < -1:
            raise StartupError(f'{where}: seed must be -1 or more, got {spec.seed}')
        names.add(spec.name)
        end = spec.stop
        out.append(spec)
    return out


class Schedule:
    """The planner's phases: switches the recognizer's knowledge and runs each index range."""

    def __init__(self, node, path: str) -> None:
        from artplan_msgs.srv import SwitchKnowledge

        self.node = node
        self.phases = read_schedule(path)
        self.client = node.create_client(SwitchKnowledge, 'switch_knowledge')

    def run(self, ex) -> None:
        """Run every phase in order (node.run_phase), each after its knowledge switch."""
        from artplan_msgs.srv import SwitchKnowledge
        from artplan_ros.nodes.planner import Refused

        node = self.node
        for spec in self.phases:
            req = SwitchKnowledge.Request(run_id=node.guard.run_id,
                                          knowledge_file=spec.knowledge_file,
                                          knowledge_from=spec.knowledge_from)
            resp = node._call(ex, self.client, req,
                              f"the recognizer to switch to phase '{spec.name}'s knowledge")
            if not resp.ok:
                raise Refused(f"recognizer refused the knowledge of phase '{spec.name}': "
                              f'{resp.error}')
            node.get_logger().info(
                f"phase '{spec.name}' ({spec.phase}, scenarios {spec.start}..{spec.stop - 1}, "
                f'seed {spec.seed}): knowledge {spec.knowledge_file or "in memory"} '
                f"({'loaded' if resp.loaded else 'new'}, {resp.n_classes} classes, "
                f'{resp.episodes} episodes)')
            node.begin_phase(spec.phase, spec.seed, spec.start, spec.results_file)
            node.run_phase(ex, spec.start, spec.stop)
            if node.stop.is_set():
                return
