# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
A small interpreter of ROS 2's YAML launch format: the subset launch/artplan.launch.yaml uses.

`ros2 launch artplan_ros artplan.launch.yaml` reads the file on a full ROS 2
install; bringup, graph.run_graph and the fleet read the same file here (no
`launch` package on PyPI), so the graph's shape (executables, names,
namespaces, parameters, remaps) is written once. Supported, and nothing else:

    launch:
    - arg: {name: NAME, default: VALUE}
    - node:
        pkg: PKG
        exec: EXECUTABLE
        name: NODE_NAME
        namespace: NS
        param: [{from: PARAMS_FILE}, {name: NAME, value: VALUE}, ...]
        remap: [{from: NAME, to: NAME}, ...]

with the substitutions `$(var NAME)` and `$(find-pkg-share PKG)` in any string.
Any other key or substitution is refused with a LaunchFileError naming it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
import re
from typing import Any

from artplan_ros.core.files import load_yaml
from artplan_ros.share import share_file
import yaml

#: the launch file of the package (share/artplan_ros/launch/, or the source tree's launch/)
LAUNCH_FILE = ('launch', 'artplan.launch.yaml')

ARG_KEYS = {'name', 'default'}
NODE_KEYS = {'pkg', 'exec', 'name', 'namespace', 'param', 'remap'}
SUBST = re.compile(r'\$\(([^()]*)\)')


class LaunchFileError(ValueError):
    """The launch file is unreadable or uses something outside the supported subset."""


@dataclass
class NodeSpec:
    """One `node` entry with every substitution resolved."""

    pkg: str
    exec: str  # noqa: A003 (the launch format's key)
    name: str
    namespace: str = ''
    #: in file order: a Path (`from:`) or a (name, value) pair
    params: list = field(default_factory=list)
    remaps: list[tuple[str, str]] = field(default_factory=list)

    def ros_args(self, values_file: Path | None = None, *, target: str = '') -> list[str]:
        """
        Return the `--ros-args` part of the node's command line (ros2 launch passes the same).

        `values_file`: where the name/value parameters were written (see
        write_values_file); they take the place of the first name/value entry.
        `target`: the node's own name in the code; its remap rules then apply to that
        node only, as when several nodes share a process: `-r target:__node:=name`, the
        others aimed at the new name (rcl matches them against the name after `__node`).
        """
        rule = f'{self.name}:' if target else ''
        out = ['-r', f'{target}:__node:={self.name}' if target else f'__node:={self.name}']
        if self.namespace:
            ns = self.namespace if self.namespace.startswith('/') else '/' + self.namespace
            out += ['-r', f'{rule}__ns:={ns}']
        placed = False
        for p in self.params:
            if isinstance(p, Path):
                out += ['--params-file', str(p)]
            elif values_file is not None and not placed:
                out += ['--params-file', str(values_file)]
                placed = True
        for src, dst in self.remaps:
            out += ['-r', f'{rule}{src}:={dst}']
        return out

    def values(self) -> dict[str, Any]:
        """Return the name/value parameters as a dict (later entries win)."""
        return {p[0]: p[1] for p in self.params if not isinstance(p, Path)}


def default_launch_file() -> Path:
    """share/artplan_ros/launch/artplan.launch.yaml (or the source tree's launch/)."""
    found = share_file(*LAUNCH_FILE)
    if found is None:
        raise LaunchFileError(
            'launch/artplan.launch.yaml not found (neither installed nor in the source tree)')
    return found


def _where(path: Path, what: str) -> str:
    return f'{path}: {what}'


def _substitute(text: Any, args: dict[str, str], path: Path, where: str) -> Any:
    if not isinstance(text, str):
        return text

    def one(m: re.Match) -> str:
        words = m.group(1).split()
        if len(words) == 2 and words[0] == 'var':
            if words[1] not in args:
                raise LaunchFileError(
                    _where(path, f'{where}: $(var {words[1]}) names no launch argument'))
            return str(args[words[1]])
        if len(words) == 2 and words[0] == 'find-pkg-share':
            from artplan_ros.share import package_share

            root = package_share(words[1])
            if root is None:
                if words[1] == 'artplan_ros':       # a source tree that was never built
                    return str(Path(__file__).resolve().parents[1])
                raise LaunchFileError(_where(path, f"{where}: package '{words[1]}' not found"))
            return str(root)
        raise LaunchFileError(_where(path, f'{where}: unsupported substitution $({m.group(1)}); '
                                           'supported: $(var NAME), $(find-pkg-share PKG)'))
    return SUBST.sub(one, text)


def _mapping(item: Any, keys: set[str], path: Path, where: str, required: tuple[str, ...]) -> dict:
    if not isinstance(item, dict):
        raise LaunchFileError(
            _where(path, f'{where} must be a mapping, got {type(item).__name__}'))
    for k in item:
        if k not in keys:
            raise LaunchFileError(
                _where(path, f"{where}: unsupported key '{k}' (supported: "
                             f"{', '.join(sorted(keys))})"))
    for k in required:
        if k not in item:
            raise LaunchFileError(_where(path, f"{where}: missing key '{k}'"))
    return item


def read_launch(path: str | Path, arguments: dict[str, str] | None = None) -> list[NodeSpec]:
    """
    Return the node entries of `path` with `arguments` (name -> value) given to its `arg`s.

    An argument not declared by an `arg` entry, an `arg` without default that
    is not given, or any key outside the subset raise LaunchFileError.
    """
    path = Path(path)
    try:
        doc = load_yaml(path.read_text(encoding='utf-8'))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise LaunchFileError(f'{path}: cannot read the launch file ({exc})') from None
    doc = _mapping(doc, {'launch'}, path, 'the top level', ('launch',))
    entries = doc['launch']
    if not isinstance(entries, list):
        raise LaunchFileError(_where(path, "'launch' must be a list of entries"))
    given = dict(arguments or {})
    args: dict[str, str] = {}
    nodes: list[NodeSpec] = []
    for i, entry in enumerate(entries):
        where = f'launch entry {i + 1}'
        if not isinstance(entry, dict) or len(entry) != 1:
            raise LaunchFileError(
                _where(path, f'{where} must be a mapping with one key (arg or node)'))
        kind, body = next(iter(entry.items()))
        if kind == 'arg':
            a = _mapping(body, ARG_KEYS, path, f'{where} (arg)', ('name',))
            name = str(a['name'])
            if name in given:
                args[name] = str(given.pop(name))
            elif 'default' in a:
                args[name] = str(_substitute(a['default'], args, path, f'{where} (arg {name})'))
            else:
                raise LaunchFileError(
                    _where(path, f"launch argument '{name}' has no default and was not given"))
        elif kind == 'node':
            nodes.append(_node(body, args, path, where))
        else:
            raise LaunchFileError(
                _where(path, f"{where}: unsupported key '{kind}' (supported: arg, node)"))
    if given:
        raise LaunchFileError(_where(path, f'unknown launch argument(s) {sorted(given)}; '
                                           f'declared: {sorted(args)}'))
    return nodes


def _node(body: Any, args: dict[str, str], path: Path, where: str) -> NodeSpec:
    n = _mapping(body, NODE_KEYS, path, f'{where} (node)', ('pkg', 'exec', 'name'))
    sub = lambda v, w: _substitute(v, args, path, f'{where} (node) {w}')  # noqa: E731
    spec = NodeSpec(
        pkg=str(sub(n['pkg'], 'pkg')),
        exec=str(sub(n['exec'], 'exec')),
        name=str(sub(n['name'], 'name')),
        namespace=str(sub(n.get('namespace', ''), 'namespace') or ''),
    )
    for j, p in enumerate(n.get('param') or []):
        w = f'param {j + 1}'
        if isinstance(p, dict) and 'from' in p:
            _mapping(p, {'from'}, path, f'{where} (node {spec.name}) {w}', ())
            spec.params.append(Path(sub(p['from'], w)))
        else:
            _mapping(p, {'name', 'value'}, path,
                     f'{where} (node {spec.name}) {w}', ('name', 'value'))
            spec.params.append((str(p['name']), sub(p['value'], w)))
    for j, r in enumerate(n.get('remap') or []):
        _mapping(r, {'from', 'to'}, path,
                 f'{where} (node {spec.name}) remap {j + 1}', ('from', 'to'))
        spec.remaps.append((str(sub(r['from'], 'remap')), str(sub(r['to'], 'remap'))))
    return spec


def write_values_file(spec: NodeSpec, path: Path) -> Path | None:
    """
    Return the node's name/value parameters as a params file (`/**/<name>:` key), or None.

    A `/**/<node>` section, as bringup's -p overrides, so a later params file
    for the same node can still override it and it works under any namespace.
    """
    values = spec.values()
    if not values:
        return None
    doc = {f'/**/{spec.name}': {'ros__parameters': values}}
    path.write_text(yaml.safe_dump(doc, sort_keys=True), encoding='utf-8')
    return path
