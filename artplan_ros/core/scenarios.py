# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Work-space scenarios and their YAML format (paper, sections 3 and 4).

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

from .files import load_yaml, read_input_file
from .mapfile import load_map_file, MapData, MapFileError
from .mapframe import heading_towards, MapFrame, to_robot_grid

MIN_SIZE = 5
MAX_SIZE = 1024
_CHARS = set('.#SG')


class ScenarioError(ValueError):
    """A malformed scenario file; the message names the file, the scenario and the problem."""


@dataclass(frozen=True, eq=False)
class Scenario:
    """One work space: obstacle grid (True = obstacle), start and goal cells (row, col)."""

    name: str
    grid: np.ndarray
    start: tuple[int, int]
    goal: tuple[int, int]
    paradigm: str = ''
    #: where the grid sits in the map frame (map_file entries); None: the inline map, heading north
    frame: MapFrame | None = None
    map_file: str = ''

    @property
    def shape(self) -> tuple[int, int]:
        return tuple(self.grid.shape)

    def to_text(self) -> str:
        """Return the map as rows of . # S G."""
        rows = [['#' if v else '.' for v in row] for row in self.grid]
        rows[self.start[0]][self.start[1]] = 'S'
        rows[self.goal[0]][self.goal[1]] = 'G'
        return '\n'.join(''.join(r) for r in rows) + '\n'

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, Scenario) and self.name == other.name
                and self.paradigm == other.paradigm and self.start == other.start
                and self.goal == other.goal and self.frame == other.frame
                and np.array_equal(self.grid, other.grid))

    __hash__ = None  # mutable array inside


def scenario_from_text(
    name: str, text: str, paradigm: str = '', where: str = '<text>'
) -> Scenario:
    """Parse one map block; `where` prefixes every error message."""
    def fail(problem: str) -> ScenarioError:
        return ScenarioError(f'{where}: scenario {name!r}: {problem}')

    if not isinstance(text, str):
        raise fail("'map' must be a block string of rows")
    rows = [r.strip() for r in text.strip('\n').splitlines()]
    rows = [r for r in rows if r]
    if not rows:
        raise fail('empty map')
    width = len(rows[0])
    for i, r in enumerate(rows):
        if len(r) != width:
            raise fail(f'ragged rows: row {i} has {len(r)} cells, row 0 has {width}')
        bad = set(r) - _CHARS
        if bad:
            raise fail(f"unknown character(s) {''.join(sorted(bad))!r} in row {i} (use . # S G)")
    n, m = len(rows), width
    if not (MIN_SIZE <= n <= MAX_SIZE and MIN_SIZE <= m <= MAX_SIZE):
        raise fail(f'map is {n}x{m}; rows and columns must be {MIN_SIZE}..{MAX_SIZE}')
    # the rows' bytes as an n x m array (every character is one of . # S G: ASCII)
    chars = np.frombuffer(''.join(rows).encode('ascii'), dtype=np.uint8).reshape(n, m)
    for ch, label in (('S', 'start'), ('G', 'goal')):
        count = int((chars == ord(ch)).sum())
        if count != 1:
            raise fail(f'needs exactly one {ch} ({label}), found {count}')
    start = tuple(int(v) for v in np.argwhere(chars == ord('S'))[0])
    goal = tuple(int(v) for v in np.argwhere(chars == ord('G'))[0])
    return Scenario(name=str(name), grid=(chars == ord('#')), start=start, goal=goal,
                    paradigm=str(paradigm or ''))


def scenario_on_map(name: str, mp: MapData, start_xy, goal_xy, paradigm: str = '',
                    where: str = '<text>', map_file: str = '') -> Scenario:
    """
    Return a work space on a loaded map.

    A work space on a loaded map: start and goal (x, y) in metres in the map frame; the
    robot faces the map axis closest to the goal bearing (core.mapframe).
    """
    def fail(problem: str) -> ScenarioError:
        return ScenarioError(f'{where}: scenario {name!r}: {problem}')

    base = MapFrame(mp.resolution, mp.origin_x, mp.origin_y, tuple(mp.grid.shape))
    cells = []
    for label, xy in (('start', start_xy), ('goal', goal_xy)):
        if (
            not isinstance(xy, (list, tuple))
            or len(xy) != 2
            or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)
                for v in xy
            )
        ):
            raise fail(f"'{label}' must be [x, y] in metres, got {xy!r}")
        cell = base.map_cell_at(float(xy[0]), float(xy[1]))
        if not base.on_map(cell):
            raise fail(f'{label} ({xy[0]}, {xy[1]}) m is off the map {mp.path}')
        if mp.grid[cell]:
            raise fail(
                f'{label} ({xy[0]}, {xy[1]}) m lies in an obstacle of {mp.path} (cell {cell})')
        cells.append(cell)
    if cells[0] == cells[1]:
        raise fail('start and goal are the same cell')
    frame = base.turned(heading_towards(cells[0], cells[1]))
    return Scenario(name=str(name), grid=to_robot_grid(mp.grid, frame.heading),
                    start=frame.robot_cell(cells[0]), goal=frame.robot_cell(cells[1]),
                    paradigm=str(paradigm or ''), frame=frame, map_file=map_file)


def _map_entry(
    entry: dict, name: str, source: str, base_dir: Path | None, cache: dict
) -> Scenario:
    """Return a `map_file` scenario entry; the map is loaded once per file."""
    ref = entry['map_file']
    if not isinstance(ref, str) or not ref:
        raise ScenarioError(f"{source}: scenario {name!r}: 'map_file' must be a path")
    for key in ('start', 'goal'):
        if key not in entry:
            raise ScenarioError(
                f"{source}: scenario {name!r}: a 'map_file' entry needs '{key}: [x, y]'")
    path = Path(ref) if Path(ref).is_absolute() or base_dir is None else base_dir / ref
    if path not in cache:
        try:
            cache[path] = load_map_file(path)
        except MapFileError as exc:
            raise ScenarioError(f'{source}: scenario {name!r}: {exc}') from None
    return scenario_on_map(
        name,
        cache[path],
        entry['start'],
        entry['goal'],
        entry.get('paradigm', ''),
        where=source,
        map_file=ref,
    )


def parse_scenarios(
    text: str, source: str = '<string>', base_dir: str | Path | None = None
) -> list[Scenario]:
    """
    Parse a scenario file's text; errors name `source`, the scenario and the problem.

    `map_file` paths are relative to `base_dir` (the scenario file's folder).
    """
    if not isinstance(text, str):
        raise ScenarioError(f'{source}: expected text, got {type(text).__name__}')
    try:
        data = load_yaml(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(f'{source}: not valid YAML: {exc}') from exc
    except (ValueError, TypeError, OverflowError) as exc:  # e.g. a bad date: 2001-02-30
        raise ScenarioError(f'{source}: not valid YAML: {type(exc).__name__}: {exc}') from exc
    except RecursionError:
        raise ScenarioError(f'{source}: not valid YAML: nested too deeply') from None
    if not isinstance(data, dict) or not isinstance(data.get('scenarios'), list):
        raise ScenarioError(f"{source}: expected a top-level list 'scenarios'")
    out: list[Scenario] = []
    names: set[str] = set()
    maps: dict = {}
    base = Path(base_dir) if base_dir is not None else None
    for i, entry in enumerate(data['scenarios']):
        label = f'#{i}'
        if not isinstance(entry, dict):
            raise ScenarioError(f'{source}: scenario {label}: entry must be a mapping')
        name = entry.get('name')
        if not isinstance(name, str) or not name:
            raise ScenarioError(f"{source}: scenario {label}: missing or non-string 'name'")
        if 'map' not in entry and 'map_file' not in entry:
            raise ScenarioError(f"{source}: scenario {name!r}: missing 'map' (or 'map_file')")
        if 'map' in entry and 'map_file' in entry:
            raise ScenarioError(
                f"{source}: scenario {name!r}: give either 'map' or 'map_file', not both")
        if name in names:
            raise ScenarioError(f'{source}: scenario {name!r}: duplicate name')
        names.add(name)
        if 'map_file' in entry:
            out.append(_map_entry(entry, name, source, base, maps))
        else:
            out.append(scenario_from_text(
                name, entry['map'], entry.get('paradigm', ''), where=source))
    return out


def load_scenarios(path: str | Path) -> list[Scenario]:
    """Read and parse a scenario YAML file; every failure is a ScenarioError naming the file."""
    path = Path(path)
    data = read_input_file(path, 'scenario file', ScenarioError)
    try:
        text = data.decode('utf-8').replace('\r\n', '\n').replace('\r',
                                                                  '\n')   # as text mode reads
    except UnicodeDecodeError as exc:
        raise ScenarioError(f'{path}: not UTF-8 text ({exc.reason} at byte {exc.start})') from None
    scenarios = parse_scenarios(text, source=str(path), base_dir=path.parent)
    if not scenarios:
        raise ScenarioError(f"{path}: the list 'scenarios' is empty")
    return scenarios


def load_scenario_files(paths: str) -> list[Scenario]:
    """
    Read several scenario files given as one string separated by os.pathsep (a:b:c), in order.

    The world's `scenario_file` may name several files: a graph run of several phases
    (artplan experiment) gives it every phase's file, and the phases' scenario indices
    follow one another. Names need to be unique within a file only.
    """
    return [s for part in load_scenario_parts(paths) for s in part]


def load_scenario_parts(paths: str) -> list[list[Scenario]]:
    """Read several scenario files (a:b:c, as load_scenario_files) and return each one's list."""
    import os

    parts = [p for p in str(paths).split(os.pathsep) if p]
    if not parts:
        raise ScenarioError(f'{paths!r}: no scenario file given')
    return [load_scenarios(part) for part in parts]


def part_start(parts: list[list[Scenario]], index: int) -> int:
    """Return the index of the first scenario of the file that holds scenario `index`."""
    start = 0
    for part in parts:
        if index < start + len(part):
            return start
        start += len(part)
    return start


class _Block(str):
    pass


def _block_representer(dumper: yaml.Dumper, data: _Block):
    return dumper.represent_scalar('tag:yaml.org,2002:str', str(data), style='|')


class _Dumper(getattr(yaml, 'CSafeDumper', yaml.SafeDumper)):
    """SafeDumper, emitting through libyaml when PyYAML has it: the same text, half the time."""


_Dumper.add_representer(_Block, _block_representer)


def dump_scenarios(scenarios: list[Scenario], header: str = '') -> str:
    """
    YAML text in the scenario format (maps as block strings); parse_scenarios inverts it.

    A map_file scenario is written as its robot-frame grid (its map frame is not kept).
    """
    items = []
    for s in scenarios:
        item = {'name': s.name}
        if s.paradigm:
            item['paradigm'] = s.paradigm
        item['map'] = _Block(s.to_text())
        items.append(item)
    body = yaml.dump({'scenarios': items}, Dumper=_Dumper, sort_keys=False, width=1000)
    if header:
        body = ''.join(f'# {line}\n' for line in header.splitlines()) + body
    return body
