# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The colcon install has the layout `ros2 run artplan_ros <name>` resolves."""

from __future__ import annotations

import os
from pathlib import Path

from conftest import REPO
import pytest

EXECUTABLES = ['world', 'vision', 'planner', 'recognizer', 'recorder', 'bringup', 'replay']


def resolve_like_ros2run(package: str, executable: str) -> Path:
    """Find an executable the way ros2run does: ament index marker, then lib/<package>/<name>."""
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if not prefix:
            continue
        marker = Path(prefix, 'share', 'ament_index', 'resource_index', 'packages', package)
        if marker.is_file():
            candidate = Path(prefix, 'lib', package, executable)
            if candidate.is_file() and os.access(candidate, os.X_OK):
                return candidate
            raise FileNotFoundError(f'{package} found in {prefix} but no executable {executable}')
    raise FileNotFoundError(f'package {package} not on AMENT_PREFIX_PATH')


@pytest.mark.parametrize('name', EXECUTABLES)
def test_ros2_run_finds_every_executable(name):
    path = resolve_like_ros2run('artplan_ros', name)
    assert path == REPO / 'install' / 'lib' / 'artplan_ros' / name
    assert path.read_text().startswith('#!'), 'console script must have a shebang'


@pytest.mark.parametrize('name', EXECUTABLES + ['artplan'])
def test_venv_has_every_console_script(name):
    """
    Check that the venv has every console script.

    The README's `.venv/bin/<name>`: pip's editable install puts each entry point there,
    run by the venv's Python.
    """
    import sys

    path = Path(sys.prefix) / 'bin' / name
    assert path.is_file() and os.access(path, os.X_OK), f'{path} is missing (scripts/setup.sh)'
    text = path.read_text()
    module = 'artplan_ros.cli' if name == 'artplan' else f'artplan_ros.nodes.{name}'
    assert text.startswith(
        f'#!{sys.prefix}/bin/python') and f'from {module} import main' in text, text


def test_unknown_package_is_not_found():
    with pytest.raises(FileNotFoundError):
        resolve_like_ros2run('artplan_does_not_exist', 'world')


def test_interface_package_is_indexed():
    prefixes = os.environ['AMENT_PREFIX_PATH'].split(os.pathsep)
    hits = [p for p in prefixes
            if Path(p, 'share/ament_index/resource_index/packages/artplan_msgs').is_file()]
    assert hits, 'artplan_msgs is not in the ament index of any prefix'
    assert Path(hits[0], 'share/artplan_msgs/msg/SensorFlags.msg').is_file()


# ---------------------------------------------------------------------------
# Layering: nothing imports upward (issue 17)

import ast  # noqa: E402, I100
import sys  # noqa: E402
import xml.etree.ElementTree as ET  # noqa: E402

PACKAGE_DIR = REPO / 'artplan_ros'
#: modules below the node layer: they must not import artplan_ros.nodes (or a node module).
#: graph.py is the one runner that starts the nodes and reads their declared parameter names
#: and bringup's exit codes (issue 14), so it may import them, lazily, inside run_graph.
LOWER = sorted(PACKAGE_DIR.glob('core/*.py')) + [
    PACKAGE_DIR / n for n in ('convert.py', 'results.py', 'experiment.py', 'fleet.py',
                              'errors.py', 'share.py', 'launch_file.py')]
ROS_MODULES = (
    'rclpy',
    'rcl_interfaces',
    'std_msgs',
    'nav_msgs',
    'geometry_msgs',
    'artplan_msgs',
    'builtin_interfaces',
    'ament_index_python',
    'action_msgs',
    'ament_flake8',
    'ament_pep257',
)
#: ROS modules whose wheel is the un-prefixed name the ros-jazzy-* wheels pin (requirements.in)
ROS_WHEEL = {'action_msgs': 'ros-action-msgs'}


def imported_modules(path: Path, root: Path = REPO) -> list[tuple[int, str]]:
    """Return (line, absolute module name) of every import in `path` (under `root`), nested too."""
    tree = ast.parse(path.read_text(encoding='utf-8'), filename=str(path))
    package = '.'.join(path.relative_to(root).with_suffix('').parts[:-1])
    out = []
    for n in ast.walk(tree):
        if isinstance(n, ast.Import):
            out += [(n.lineno, a.name) for a in n.names]
        elif isinstance(n, ast.ImportFrom):
            if n.level:
                base = package.split('.')[: len(package.split('.')) - n.level + 1]
                mod = '.'.join(base + ([n.module] if n.module else []))
            else:
                mod = n.module
            out += [(n.lineno, mod)] + [(n.lineno, f'{mod}.{a.name}') for a in n.names]
    return out


def upward_imports(files, root: Path = REPO) -> list[str]:
    bad = []
    for f in files:
        rel = f.relative_to(root)
        for line, mod in imported_modules(f, root):
            if mod == 'artplan_ros.nodes' or mod.startswith('artplan_ros.nodes.'):
                bad.append(f'{rel}:{line}: imports {mod}')
            if rel.parts[:2] == ('artplan_ros', 'core') or f.name == 'errors.py':
                if mod.split('.')[0] in ROS_MODULES:
                    bad.append(f'{rel}:{line}: ROS-free module imports {mod}')
    return bad


def test_no_module_below_the_nodes_imports_upward():
    assert len(LOWER) > 15, LOWER
    bad = upward_imports(LOWER)
    assert not bad, '\n'.join(bad)


def test_the_upward_import_check_catches_one(tmp_path):
    planted = tmp_path / 'artplan_ros' / 'core' / 'planted.py'
    planted.parent.mkdir(parents=True)
    planted.write_text('def f():\n    from ..nodes.common import BadInput\n    import rclpy\n')
    bad = upward_imports([planted], root=tmp_path)
    assert bad == ['artplan_ros/core/planted.py:2: imports artplan_ros.nodes.common',
                   'artplan_ros/core/planted.py:2: imports artplan_ros.nodes.common.BadInput',
                   'artplan_ros/core/planted.py:3: ROS-free module imports rclpy'], bad


def test_share_folders_come_from_the_ament_index():
    """Check no hand-written AMENT_PREFIX_PATH loop is left (ament_index_python does it)."""
    hits = [str(p.relative_to(REPO)) for p in PACKAGE_DIR.rglob('*.py')
            if 'AMENT_PREFIX_PATH' in p.read_text(encoding='utf-8')]
    assert not hits, hits


# ---------------------------------------------------------------------------
# Dependencies declared where ROS users look (issue 17)

#: third-party Python modules -> rosdep key (ROS packages: the module name is the key)
ROSDEP = {
    'numpy': 'python3-numpy',
    'scipy': 'python3-scipy',
    'numba': 'python3-numba',
    'yaml': 'python3-yaml',
    'matplotlib': 'python3-matplotlib',
    'tqdm': 'python3-tqdm',
    'sklearn': 'python3-sklearn',
    'rosbags': 'python3-rosbags-pip',
    'pytest': 'python3-pytest',
    'hypothesis': 'python3-hypothesis',
    'PIL': 'python3-pil',
    'mcap': 'python3-mcap-pip',
    'mcap_ros2': 'python3-mcap-ros2-support-pip',
    'artlib': 'python3-artlib-pip',
    'foxglove': 'python3-foxglove-sdk-pip',
    'websockets': 'python3-websockets',
    'catkin_pkg': 'python3-catkin-pkg',
}
#: built by scripts/setup.sh from msg_defs/ (not on PyPI); colcon builds it from the workspace
BUILT_HERE = {'artplan_msgs'}
#: the test suite's own helper modules
TEST_HELPERS = {'conftest', 'ros_helpers', 'rel_helpers',
                'knowledge_helpers', 'map_helpers', 'bench'}


def third_party_imports(files) -> dict[str, str]:
    """Map each top-level module outside the stdlib and the package to its first importer."""
    out: dict[str, str] = {}
    for f in files:
        for line, mod in imported_modules(f):
            top = mod.split('.')[0]
            if (
                top in sys.stdlib_module_names
                or top in ('artplan_ros', '__future__')
                or top in TEST_HELPERS
            ):
                continue
            if top.startswith('test_'):
                continue
            out.setdefault(top, f'{f.relative_to(REPO)}:{line}')
    return out


def requirement_names() -> set[str]:
    names = set()
    for line in (REPO / 'requirements.in').read_text().splitlines():
        line = line.split('#', 1)[0].strip()
        if line:
            names.add(line.split('[')[0].split('=')[0].split('<')[0].split('>')[0].strip().lower()
                      .replace('_', '-'))
    return names


def package_xml_keys() -> dict[str, set[str]]:
    root = ET.parse(REPO / 'package.xml').getroot()
    keys: dict[str, set[str]] = {'exec': set(), 'test': set()}
    for el in root:
        if el.tag in ('exec_depend', 'depend', 'run_depend'):
            keys['exec'].add(el.text.strip())
        elif el.tag == 'test_depend':
            keys['test'].add(el.text.strip())
    return keys


def undeclared(imports: dict[str, str], xml_keys: set[str], reqs: set[str]) -> list[str]:
    from importlib.metadata import packages_distributions

    dists = packages_distributions()
    bad = []
    for mod, where in sorted(imports.items()):
        key = mod if mod in ROS_MODULES else ROSDEP.get(mod)
        if key is None:
            bad.append(f'{mod} ({where}): no rosdep key known; add it to package.xml and ROSDEP '
                       f'here')
            continue
        if key not in xml_keys:
            bad.append(
                f'{mod} ({where}): package.xml lacks '
                f"<{'exec' if xml_keys else 'test'}_depend>{key}")
        if mod in BUILT_HERE:
            continue
        wanted = ({ROS_WHEEL.get(mod, f"ros-jazzy-{mod.replace('_', '-')}")} if mod in ROS_MODULES
                  else {d.lower().replace('_', '-') for d in dists.get(mod, [mod])})
        if not wanted & reqs:
            bad.append(f'{mod} ({where}): requirements.in names none of {sorted(wanted)}')
    return bad


def test_every_run_time_import_is_declared():
    """Check artplan_ros/ imports are in requirements.in and package.xml (its rosdep key)."""
    imports = third_party_imports(PACKAGE_DIR.rglob('*.py'))
    assert {'rclpy', 'numpy', 'numba', 'yaml'} <= set(
        imports), imports     # the walk saw the package
    bad = undeclared(imports, package_xml_keys()['exec'], requirement_names())
    assert not bad, '\n'.join(bad)


def test_every_test_import_is_declared():
    """Check test-only imports are in package.xml <test_depend> and requirements.in."""
    keys = package_xml_keys()
    imports = third_party_imports(REPO.joinpath('test').rglob('*.py'))
    assert {'pytest', 'hypothesis', 'artlib'} <= set(imports), imports
    bad = undeclared(imports, keys['exec'] | keys['test'], requirement_names())
    assert not bad, '\n'.join(bad)


def test_the_declaration_check_catches_an_undeclared_import():
    imports = {'numba': 'x.py:1', 'rclpy': 'x.py:2', 'requests': 'x.py:3'}
    bad = undeclared(imports, {'rclpy'}, {'ros-jazzy-rclpy'})
    assert bad == ['numba (x.py:1): package.xml lacks <exec_depend>python3-numba',
                   "numba (x.py:1): requirements.in names none of ['numba']",
                   'requests (x.py:3): no rosdep key known; add it to package.xml and ROSDEP '
                   'here'], bad
