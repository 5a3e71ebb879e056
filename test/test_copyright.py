# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Copyright check standing in for ament_copyright (which has no Jazzy wheel).

Every non-empty Python file of the package, its tests, benchmarks and scripts opens (after an
optional shebang) with a short header naming the holder and the licence of package.xml:

    # Copyright 2026 artplan_ros maintainers
    # SPDX-License-Identifier: Apache-2.0
"""

from pathlib import Path
import re

from catkin_pkg.package import parse_package
import pytest

REPO = Path(__file__).resolve().parents[1]
COPYRIGHT = re.compile(r'# Copyright (\d{4})(-\d{4})? \S.*')


def package_licence() -> str:
    """Return the one licence that package.xml declares."""
    (licence,) = parse_package(str(REPO)).licenses
    return str(licence)


def python_files(paths: list[str]) -> list[Path]:
    """Return the .py files under `paths`, skipping folders that start with '.' or '_'."""
    found = []
    for path in map(Path, paths):
        if path.is_file():
            found.append(path)
            continue
        for file in sorted(path.rglob('*.py')):
            parts = file.relative_to(path).parts[:-1]
            if not any(part[0] in '._' for part in parts):
                found.append(file)
    return found


def header_problems(files: list[Path], licence: str) -> list[str]:
    """Return one line per file whose leading comment lacks the copyright or licence line."""
    problems = []
    for file in files:
        lines = file.read_text(encoding='utf-8').splitlines()
        if not any(line.strip() for line in lines):
            continue  # an empty file (e.g. __init__.py) has nothing to license
        if lines[0].startswith('#!'):
            lines = lines[1:]
        head = []
        for line in lines:
            if not line.startswith('#'):
                break
            head.append(line.rstrip())
        if not any(COPYRIGHT.fullmatch(line) for line in head):
            problems.append(f'{file}: no "# Copyright <year> <holder>" line at the top')
        if f'# SPDX-License-Identifier: {licence}' not in head:
            problems.append(f'{file}: no "# SPDX-License-Identifier: {licence}" line at the top')
    return problems


@pytest.fixture
def copyright_reports_planted_errors(tmp_path):
    """Prove the check can fail: one file without a header, one with another licence."""
    bare = tmp_path / 'bare.py'
    bare.write_text('"""A module."""\n')
    other = tmp_path / 'other.py'
    other.write_text('#!/usr/bin/env python3\n# Copyright 2026 someone\n'
                     '# SPDX-License-Identifier: MIT\n')
    good = tmp_path / 'good.py'
    good.write_text('# Copyright 2026 someone\n# SPDX-License-Identifier: Apache-2.0\n')
    problems = header_problems([bare, other, good], 'Apache-2.0')
    assert [p.split(':')[0] for p in problems] == [str(bare), str(bare), str(other)], problems


@pytest.mark.linter
def test_copyright(copyright_reports_planted_errors, lint_paths):
    files = python_files(lint_paths)
    assert len(files) > 50, files  # the walk found the sources
    problems = header_problems(files, package_licence())
    assert not problems, '\n'.join(problems)
