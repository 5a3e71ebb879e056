"""The paper's section-4 protocol and single runs, over either engine.

A *phase* is one robot process lifetime: a planner seeded once with the seed,
an experience loaded from a knowledge file (or fresh), the scenarios solved in
the given order, the experience saved to a knowledge file. Both engines run a
phase the same way (docs/architecture.md), so a seed gives the same episodes.

The experiment (docs/paper-readings.md):
  train-organized  a robot with no experience, config/scenarios/training.yaml in file order;
  train-random     a fresh robot, the same 134 samples in a seeded random order;
  test             the robot trained in organised order (its knowledge file) solving
                   config/scenarios/random.yaml.
"""

from __future__ import annotations

import os
import random
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

from .core.scenarios import Scenario, ScenarioError, dump_scenarios, load_scenarios
from .core.types import EpisodeResult

ENGINES = ("graph", "inprocess")
PHASE_FILES = {"train-organized": "training.yaml", "train-random": "training.yaml",
               "test": "random.yaml"}
Progress = Callable[[EpisodeResult], None]


class ExperimentError(ValueError):
    """A problem with the experiment's inputs; the message names the file and the problem."""


def scenarios_dir() -> Path:
    """config/scenarios of the source tree, else share/artplan_ros/config/scenarios."""
    src = Path(__file__).resolve().parents[1] / "config" / "scenarios"
    if (src / "training.yaml").is_file():
        return src
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        cand = Path(prefix) / "share" / "artplan_ros" / "config" / "scenarios"
        if prefix and (cand / "training.yaml").is_file():
            return cand
    raise ExperimentError(f"{src}: the embedded default scenarios (training.yaml, random.yaml) "
                          "are missing")


def read_scenarios(path: str | Path) -> list[Scenario]:
    """load_scenarios, with an error the parser did not name still a ScenarioError (never a traceback)."""
    try:
        return load_scenarios(path)
    except ScenarioError:
        raise
    except (ValueError, TypeError, AttributeError) as exc:
        raise ScenarioError(f"{path}: malformed scenario file ({exc})") from None


def random_order(n: int, seed: int) -> list[int]:
    """The train-random sample order: a permutation of range(n) from random.Random(seed)."""
    order = list(range(n))
    random.Random(seed).shuffle(order)
    return order


# ---------------------------------------------------------------------------
# engines


def core_params(params_file: str | Path | None = None) -> dict[str, dict]:
    """The core constructor arguments the graph's parameter file gives the nodes.

    Reads config/artplan.yaml (the file bringup passes to every node; `/**` and
    `/**/<node>` keys) and keeps, per node, the keys that are keyword arguments
    of its core object: planner -> Planner, vision -> VisionSensor, recognizer ->
    Experience (knowledge_reading + ShadowedART). So the in-process engine runs
    with the values the graph runs with.
    """
    import yaml

    if params_file is None:
        from .nodes.bringup import default_params_file
        params_file = default_params_file()
    if params_file is None:
        return {}
    path = Path(params_file)
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ExperimentError(f"{path}: cannot read the parameter file ({exc})") from None
    if not isinstance(doc, dict):
        raise ExperimentError(f"{path}: expected a mapping of node keys")

    def section(key: str) -> dict:
        sec = doc.get(key) or {}
        vals = sec.get("ros__parameters", {}) if isinstance(sec, dict) else {}
        return vals if isinstance(vals, dict) else {}

    out: dict[str, dict] = {}
    for node, keys in _core_keys().items():
        merged = {**section("/**"), **section(f"/**/{node}"), **section(node)}
        vals = {k: v for k, v in merged.items() if k in keys}
        if vals:
            out[node] = vals
    return out


def _core_keys() -> dict[str, set[str]]:
    """Per node, the parameter names that are keyword arguments of its core object."""
    import inspect

    from .core.art import ShadowedART
    from .core.planner import PARAMETERS as PLANNER_PARAMS
    from .core.vision import VisionSensor

    def kwargs_of(fn) -> set[str]:
        return {n for n, p in inspect.signature(fn).parameters.items()
                if n != "self" and p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)}

    return {"planner": set(PLANNER_PARAMS), "vision": kwargs_of(VisionSensor.__init__),
            "recognizer": kwargs_of(ShadowedART.__init__) | {"knowledge_reading"}}


def with_overrides(base: dict[str, dict], overrides: dict | None) -> dict[str, dict]:
    """core_params() updated by a graph run's parameter overrides ({'rho': 0.6} or
    {'recognizer': {...}}, as graph.split_params reads them), core keys only."""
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
    """The initiation phase (sec. 3.2.2, steps 2-7) as a knowledge file: a fresh robot's network
    initiated with the CCS centres among all the training structures (the views the robot
    will see at each training start), with an empty plan library. Both engines' training
    phases start from it, so they see the same network."""
    from .core.experience import Experience
    from .core.persistence import save_knowledge
    from .core.vision import VisionSensor

    experience = Experience(**params.get("recognizer", {}))
    experience.initiate(VisionSensor(**params.get("vision", {})).structure_views(training))
    path.parent.mkdir(parents=True, exist_ok=True)
    save_knowledge(path, experience)
    return path


class InprocessEngine:
    """Runs a phase with the core library in this process (core/engine.run_scenarios)."""

    name = "inprocess"

    def __init__(self, params: dict | None = None):
        self.params = params if params is not None else core_params()

    def core_params(self) -> dict[str, dict]:
        """The core constructor arguments this engine's phases run with."""
        return self.params

    def run_phase(self, scenarios: Sequence[Scenario], scenarios_file: Path, *, seed: int,
                  phase: str, out_dir: Path, knowledge_in: Path | None = None,
                  knowledge_out: Path | None = None, bag: bool = False,
                  progress: Progress | None = None) -> list[EpisodeResult]:
        from .core.engine import run_scenarios
        from .core.experience import Experience
        from .core.persistence import load_knowledge, save_knowledge
        from .core.planner import Planner
        from .core.vision import VisionSensor

        p = self.params
        experience = (load_knowledge(knowledge_in) if knowledge_in is not None
                      else Experience(**p.get("recognizer", {})))
        planner = Planner(seed=seed, **p.get("planner", {}))
        vision = VisionSensor(**p.get("vision", {}))
        results = run_scenarios(scenarios, planner, experience, vision, phase=phase,
                                start_index=0, progress=progress)
        if knowledge_out is not None:
            save_knowledge(knowledge_out, experience)
        return results


class GraphEngine:
    """Runs a phase over the node graph (graph.run_graph: real processes over Fast DDS)."""

    name = "graph"

    def __init__(self, params: dict | None = None, env: dict | None = None,
                 bag_dir: Path | None = None, **graph_kwargs):
        self.params = params or {}
        self.env = env
        self.bag_dir = Path(bag_dir) if bag_dir is not None else None
        self.graph_kwargs = graph_kwargs

    def core_params(self) -> dict[str, dict]:
        """The core constructor arguments the nodes run with: the parameter file's, overridden."""
        return with_overrides(core_params(), self.params)

    def run_phase(self, scenarios: Sequence[Scenario], scenarios_file: Path, *, seed: int,
                  phase: str, out_dir: Path, knowledge_in: Path | None = None,
                  knowledge_out: Path | None = None, bag: bool = False,
                  progress: Progress | None = None) -> list[EpisodeResult]:
        from .graph import run_graph

        knowledge = None
        if knowledge_out is not None:
            knowledge_out.parent.mkdir(parents=True, exist_ok=True)
            if knowledge_in is not None and knowledge_in != knowledge_out:
                shutil.copyfile(knowledge_in, knowledge_out)
            knowledge = knowledge_out
        elif knowledge_in is not None:
            knowledge = knowledge_in
        kwargs = dict(self.graph_kwargs)
        if self.env is not None:
            kwargs["env"] = self.env
        if progress is not None:
            kwargs["progress"] = progress
        results = run_graph(scenarios_file, seed=seed, out_dir=out_dir, phase=phase,
                            start_index=0, knowledge=knowledge, bag=bag, params=self.params,
                            run_name=phase, **kwargs)
        if bag and self.bag_dir is not None:          # gather every phase's bag in one place
            src = Path(out_dir) / "bags" / phase
            if src.is_dir() and src.resolve() != (self.bag_dir / phase).resolve():
                self.bag_dir.mkdir(parents=True, exist_ok=True)
                dst = self.bag_dir / phase
                if dst.exists():
                    shutil.rmtree(dst)
                shutil.move(str(src), str(dst))
        return results


def make_engine(name: str, **kwargs):
    if name == "inprocess":
        return InprocessEngine(kwargs.get("params"))
    if name == "graph":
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


#: where graph runs record their bags: bags/<output folder name>/<phase>/ (relative to the working directory)
BAGS_ROOT = Path("bags")


def run_file(scenarios_file: str | Path, engine, *, seed: int, out_dir: Path,
             knowledge: Path | None = None, bag: bool = False,
             progress_factory: Callable[[str, int], tuple[Progress, Callable[[], None]]] | None = None
             ) -> RunOutput:
    """`artplan run`: one robot solves the file's scenarios in file order (phase 'run')."""
    scenarios_file = Path(scenarios_file)
    scenarios = read_scenarios(scenarios_file)
    knowledge_in = knowledge if knowledge is not None and knowledge.exists() else None
    if bag and engine.name == "graph":
        engine.bag_dir = BAGS_ROOT / out_dir.name
    t0 = time.monotonic()
    progress, close = (progress_factory("run", len(scenarios)) if progress_factory
                       else (None, lambda: None))
    try:
        episodes = engine.run_phase(scenarios, scenarios_file, seed=seed, phase="run",
                                    out_dir=out_dir, knowledge_in=knowledge_in,
                                    knowledge_out=knowledge, bag=bag, progress=progress)
    finally:
        close()
    wall = time.monotonic() - t0
    files = {"knowledge": knowledge} if knowledge is not None and knowledge.exists() else {}
    if bag and engine.name == "graph":
        files["bags"] = engine.bag_dir
    return RunOutput(list(episodes), out_dir, files, {"run": wall}, wall)


def run_experiment(engine, *, seed: int, out_dir: Path, data_dir: Path | None = None,
                   progress_factory=None, initiation: bool = True) -> RunOutput:
    """The three phases of section 4; writes scenario orders and knowledge files under out_dir.

    With `initiation` (the paper's protocol) each training run starts from a network that
    CCS initiated with the most distinctive training structures (knowledge/initiated.json);
    without it, from an empty network (the order-invariance check's control).
    """
    data_dir = Path(data_dir) if data_dir is not None else scenarios_dir()
    training_file, random_file = data_dir / "training.yaml", data_dir / "random.yaml"
    training = read_scenarios(training_file)
    random_set = read_scenarios(random_file)
    order = random_order(len(training), seed)
    shuffled = [training[i] for i in order]
    scen_dir, kn_dir = out_dir / "scenarios", out_dir / "knowledge"
    scen_dir.mkdir(parents=True, exist_ok=True)
    kn_dir.mkdir(parents=True, exist_ok=True)
    shuffled_file = scen_dir / "train-random.yaml"
    shuffled_file.write_text(dump_scenarios(
        shuffled, header=f"{training_file.name} in the random order of seed {seed} "
                         f"(random.Random({seed}).shuffle)"), encoding="utf-8")
    initiated = (initiate_knowledge(training, kn_dir / "initiated.json", engine.core_params())
                 if initiation else None)
    plan = [
        ("train-organized", training, training_file, initiated, kn_dir / "organized.json"),
        ("train-random", shuffled, shuffled_file, initiated, kn_dir / "random.json"),
        ("test", random_set, random_file, kn_dir / "organized.json", kn_dir / "experienced.json"),
    ]
    episodes: list[EpisodeResult] = []
    times: dict[str, float] = {}
    t_all = time.monotonic()
    if engine.name == "graph":
        engine.bag_dir = BAGS_ROOT / out_dir.name
    for phase, scenarios, file, k_in, k_out in plan:
        t0 = time.monotonic()
        progress, close = (progress_factory(phase, len(scenarios)) if progress_factory
                           else (None, lambda: None))
        try:
            episodes += engine.run_phase(scenarios, file, seed=seed, phase=phase,
                                         out_dir=out_dir / "graph" / phase
                                         if engine.name == "graph" else out_dir,
                                         knowledge_in=k_in, knowledge_out=k_out,
                                         bag=engine.name == "graph", progress=progress)
        finally:
            close()
        times[phase] = time.monotonic() - t0
    files = {"scenarios_random_order": shuffled_file,
             "knowledge_initiated": kn_dir / "initiated.json",
             "knowledge_organized": kn_dir / "organized.json",
             "knowledge_random": kn_dir / "random.json",
             "knowledge_experienced": kn_dir / "experienced.json"}
    if engine.name == "graph":
        files["bags"] = engine.bag_dir
    files = {k: v for k, v in files.items() if v.exists()}
    return RunOutput(episodes, out_dir, files, times, time.monotonic() - t_all)
