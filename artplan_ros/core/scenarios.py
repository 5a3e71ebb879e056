"""Work-space scenarios and their YAML format (paper, sections 3 and 4).

A scenario file is a YAML mapping with a top-level list ``scenarios``; each
entry has ``name``, optional ``paradigm`` and ``map``: a block string of
equal-length rows where ``.`` is free, ``#`` an obstacle, ``S`` the robot's
start and ``G`` the goal (one of each). Row 0 is the top, the goal side.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from .files import read_input_file

MIN_SIZE = 5
MAX_SIZE = 256
_CHARS = set(".#SG")


class ScenarioError(ValueError):
    """A malformed scenario file; the message names the file, the scenario and the problem."""


@dataclass(frozen=True, eq=False)
class Scenario:
    """One work space: obstacle grid (True = obstacle), start and goal cells (row, col)."""

    name: str
    grid: np.ndarray
    start: tuple[int, int]
    goal: tuple[int, int]
    paradigm: str = ""

    @property
    def shape(self) -> tuple[int, int]:
        return tuple(self.grid.shape)

    def to_text(self) -> str:
        """The map as rows of . # S G."""
        rows = [["#" if v else "." for v in row] for row in self.grid]
        rows[self.start[0]][self.start[1]] = "S"
        rows[self.goal[0]][self.goal[1]] = "G"
        return "\n".join("".join(r) for r in rows) + "\n"

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, Scenario) and self.name == other.name
                and self.paradigm == other.paradigm and self.start == other.start
                and self.goal == other.goal and np.array_equal(self.grid, other.grid))

    __hash__ = None  # mutable array inside


def scenario_from_text(name: str, text: str, paradigm: str = "", where: str = "<text>") -> Scenario:
    """Parse one map block; `where` prefixes every error message."""
    def fail(problem: str) -> ScenarioError:
        return ScenarioError(f"{where}: scenario {name!r}: {problem}")

    if not isinstance(text, str):
        raise fail("'map' must be a block string of rows")
    rows = [r.strip() for r in text.strip("\n").splitlines()]
    rows = [r for r in rows if r]
    if not rows:
        raise fail("empty map")
    width = len(rows[0])
    for i, r in enumerate(rows):
        if len(r) != width:
            raise fail(f"ragged rows: row {i} has {len(r)} cells, row 0 has {width}")
        bad = set(r) - _CHARS
        if bad:
            raise fail(f"unknown character(s) {''.join(sorted(bad))!r} in row {i} (use . # S G)")
    n, m = len(rows), width
    if not (MIN_SIZE <= n <= MAX_SIZE and MIN_SIZE <= m <= MAX_SIZE):
        raise fail(f"map is {n}x{m}; rows and columns must be {MIN_SIZE}..{MAX_SIZE}")
    chars = np.array([list(r) for r in rows])
    for ch, label in (("S", "start"), ("G", "goal")):
        count = int((chars == ch).sum())
        if count != 1:
            raise fail(f"needs exactly one {ch} ({label}), found {count}")
    start = tuple(int(v) for v in np.argwhere(chars == "S")[0])
    goal = tuple(int(v) for v in np.argwhere(chars == "G")[0])
    return Scenario(name=str(name), grid=(chars == "#"), start=start, goal=goal,
                    paradigm=str(paradigm or ""))


def parse_scenarios(text: str, source: str = "<string>") -> list[Scenario]:
    """Parse a scenario file's text; errors name `source`, the scenario and the problem."""
    if not isinstance(text, str):
        raise ScenarioError(f"{source}: expected text, got {type(text).__name__}")
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{source}: not valid YAML: {exc}") from exc
    except (ValueError, TypeError, OverflowError) as exc:  # e.g. a bad date: 2001-02-30
        raise ScenarioError(f"{source}: not valid YAML: {type(exc).__name__}: {exc}") from exc
    except RecursionError:
        raise ScenarioError(f"{source}: not valid YAML: nested too deeply") from None
    if not isinstance(data, dict) or not isinstance(data.get("scenarios"), list):
        raise ScenarioError(f"{source}: expected a top-level list 'scenarios'")
    out: list[Scenario] = []
    names: set[str] = set()
    for i, entry in enumerate(data["scenarios"]):
        label = f"#{i}"
        if not isinstance(entry, dict):
            raise ScenarioError(f"{source}: scenario {label}: entry must be a mapping")
        name = entry.get("name")
        if not isinstance(name, str) or not name:
            raise ScenarioError(f"{source}: scenario {label}: missing or non-string 'name'")
        if "map" not in entry:
            raise ScenarioError(f"{source}: scenario {name!r}: missing 'map'")
        if name in names:
            raise ScenarioError(f"{source}: scenario {name!r}: duplicate name")
        names.add(name)
        out.append(scenario_from_text(name, entry["map"], entry.get("paradigm", ""), where=source))
    return out


def load_scenarios(path: str | Path) -> list[Scenario]:
    """Read and parse a scenario YAML file; every failure is a ScenarioError naming the file."""
    path = Path(path)
    data = read_input_file(path, "scenario file", ScenarioError)
    try:
        text = data.decode("utf-8").replace("\r\n", "\n").replace("\r", "\n")   # as text mode reads
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    scenarios = parse_scenarios(text, source=str(path))
    if not scenarios:
        raise ScenarioError(f"{path}: the list 'scenarios' is empty")
    return scenarios


class _Block(str):
    pass


def _block_representer(dumper: yaml.Dumper, data: _Block):
    return dumper.represent_scalar("tag:yaml.org,2002:str", str(data), style="|")


class _Dumper(yaml.SafeDumper):
    pass


_Dumper.add_representer(_Block, _block_representer)


def dump_scenarios(scenarios: list[Scenario], header: str = "") -> str:
    """YAML text in the scenario format (maps as block strings); parse_scenarios inverts it."""
    items = []
    for s in scenarios:
        item = {"name": s.name}
        if s.paradigm:
            item["paradigm"] = s.paradigm
        item["map"] = _Block(s.to_text())
        items.append(item)
    body = yaml.dump({"scenarios": items}, Dumper=_Dumper, sort_keys=False, width=1000)
    if header:
        body = "".join(f"# {line}\n" for line in header.splitlines()) + body
    return body
