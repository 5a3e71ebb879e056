# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The package uses only public API of rclpy and every other library (issue 17).

Every module under artplan_ros/ is parsed (ast) and these are refused:
- `rclpy.impl`, `_rclpy` (rclpy's private C binding) anywhere;
- `take_message` (the binding's private take) anywhere;
- an underscore-prefixed attribute of an imported foreign module (`atexit._run_exitfuncs`);
- a call of an underscore-prefixed attribute that the package itself never defines
  (`node._wake_executor()`: another library's private method on its object).
Only bench/'s lean ring keeps private calls, as the measured ceiling.
"""

from __future__ import annotations

import ast
from pathlib import Path

from conftest import REPO

PACKAGE = REPO / 'artplan_ros'
FORBIDDEN_NAMES = {'_rclpy', 'take_message'}


def _is_private(name: str) -> bool:
    return name.startswith('_') and not name.startswith('__')


def own_private_names(trees) -> set[str]:
    """Underscore names the package defines itself: functions, classes, attributes, variables."""
    names: set[str] = set()
    for tree in trees:
        for n in ast.walk(tree):
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                names.add(n.name)
            elif isinstance(n, ast.Attribute) and isinstance(n.ctx, ast.Store):
                names.add(n.attr)
            elif isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store):
                names.add(n.id)
            elif isinstance(n, ast.arg):
                names.add(n.arg)
    return {x for x in names if _is_private(x)}


def _root(node: ast.AST) -> str | None:
    while isinstance(node, ast.Attribute):
        node = node.value
    return node.id if isinstance(node, ast.Name) else None


def private_api_uses(tree: ast.AST, own: set[str]) -> list[tuple[int, str]]:
    """(line, what) for every private use of another library in one module."""
    foreign: set[str] = set()          # names bound to modules/objects of other libraries
    found: list[tuple[int, str]] = []
    for n in ast.walk(tree):
        if isinstance(n, ast.Import):
            for a in n.names:
                if a.name.startswith('rclpy.impl') or '_rclpy' in a.name:
                    found.append((n.lineno, f'import {a.name}'))
                if not a.name.startswith('artplan_ros'):
                    foreign.add((a.asname or a.name).split('.')[0])
        elif isinstance(n, ast.ImportFrom) and n.level == 0 and n.module:
            if n.module.startswith('rclpy.impl') or '_rclpy' in n.module:
                found.append((n.lineno, f'from {n.module} import ...'))
            if not n.module.startswith('artplan_ros'):
                for a in n.names:
                    if _is_private(a.name) or a.name in FORBIDDEN_NAMES:
                        found.append((n.lineno, f'from {n.module} import {a.name}'))
                    foreign.add(a.asname or a.name)
    for n in ast.walk(tree):
        if isinstance(n, ast.Name) and n.id in FORBIDDEN_NAMES:
            found.append((n.lineno, n.id))
        elif isinstance(n, ast.Attribute):
            if n.attr in FORBIDDEN_NAMES:
                found.append((n.lineno, ast.unparse(n)))
            elif _is_private(n.attr) and _root(n) in foreign:
                found.append((n.lineno, ast.unparse(n)))
        elif (
            isinstance(n, ast.Call)
            and isinstance(n.func, ast.Attribute)
            and _is_private(n.func.attr)
            and n.func.attr not in own
        ):
            found.append((n.lineno, ast.unparse(n.func) + '()'))
    return sorted(set(found))


def _package_trees() -> dict[Path, ast.AST]:
    files = sorted(PACKAGE.rglob('*.py'))
    assert len(files) > 30, files           # the walk found the package
    return {p: ast.parse(p.read_text(encoding='utf-8'), filename=str(p)) for p in files}


def test_the_package_uses_no_private_api_of_other_libraries():
    trees = _package_trees()
    own = own_private_names(trees.values())
    bad = [f'{p.relative_to(REPO)}:{line}: {what}' for p, t in trees.items()
           for line, what in private_api_uses(t, own)]
    assert not bad, 'private API of another library:\n' + '\n'.join(bad)


PLANTED = """
import atexit
import rclpy
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.executors import _private_helper


def spin(node, sub):
    ws = _rclpy.WaitSet(1, 0, 0, 0, 0, 0, node.context.handle)
    msg = sub.handle.take_message(sub.msg_type, sub.raw)
    node._wake_executor()
    rclpy._private = 1
    atexit._run_exitfuncs()
    self._own_helper()
"""


def test_the_check_catches_a_planted_example():
    """Each kind of private use is named with its line; the package's own privates are not."""
    tree = ast.parse(PLANTED)
    found = private_api_uses(tree, own={'_own_helper'})
    text = '\n'.join(f'{line}: {what}' for line, what in found)
    for line, what in [(4, 'from rclpy.impl.implementation_singleton import ...'),
                       (5, 'from rclpy.executors import _private_helper'),
                       (9, '_rclpy'), (10, 'sub.handle.take_message'),
                       (11, 'node._wake_executor()'), (12, 'rclpy._private'),
                       (13, 'atexit._run_exitfuncs')]:
        assert (line, what) in found, f'missed line {line} {what!r} in:\n{text}'
    assert not any('_own_helper' in what for _, what in found), text
