# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
package.xml check standing in for ament_xmllint (which has no Jazzy wheel).

No XSD validator or copy of package_format3.xsd is in the venv, so the rules of that schema
(REP 149, format 3) are checked structurally here, and catkin_pkg, the parser colcon and
rosdep use, must read the manifest without a warning.
"""

from pathlib import Path
import re
import xml.etree.ElementTree as ET

from catkin_pkg.package import parse_package
import pytest

REPO = Path(__file__).resolve().parents[1]
SCHEMA = 'http://download.ros.org/schema/package_format3.xsd'
DEPENDS = ('build_depend', 'build_export_depend', 'buildtool_depend', 'buildtool_export_depend',
           'exec_depend', 'depend', 'doc_depend', 'test_depend', 'conflict', 'replace')
# The <package> sequence of package_format3.xsd: (element names, least, most occurrences).
SEQUENCE = (
    (('name',), 1, 1), (('version',), 1, 1), (('description',), 1, 1),
    (('maintainer',), 1, None), (('license',), 1, None), (('url',), 0, None),
    (('author',), 0, None), (DEPENDS, 0, None), (('group_depend',), 0, None),
    (('member_of_group',), 0, None), (('export',), 0, 1),
)
ATTRIBUTES = {
    'version': {'compatibility'}, 'maintainer': {'email'}, 'author': {'email'},
    'license': {'file'}, 'url': {'type'}, 'group_depend': {'condition'},
    'member_of_group': {'condition'},
    **{d: {'version_lt', 'version_lte', 'version_eq', 'version_gte', 'version_gt', 'condition'}
       for d in DEPENDS},
}
NAME = re.compile(r'[a-z](_?[a-z0-9]+)*')
VERSION = re.compile(r'(0|[1-9][0-9]*)\.(0|[1-9][0-9]*)\.(0|[1-9][0-9]*)')


def manifest_problems(path: Path) -> list[str]:
    """Return one line per rule of package_format3.xsd that the manifest at `path` breaks."""
    text = path.read_text(encoding='utf-8')
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        return [f'{path}: not well-formed XML: {err}']
    problems = []
    if f'href="{SCHEMA}"' not in text:
        problems.append(f'{path}: no <?xml-model href="{SCHEMA}" ...?> line')
    if root.tag != 'package' or root.get('format') != '3':
        problems.append(f'{path}: the root is not <package format="3">')
    if set(root.attrib) - {'format'}:
        problems.append(f'{path}: <package> has unknown attributes {sorted(root.attrib)}')
    children = list(root)
    at = 0
    for names, least, most in SEQUENCE:
        count = 0
        while at < len(children) and children[at].tag in names:
            at, count = at + 1, count + 1
        if count < least or (most is not None and count > most):
            problems.append(f'{path}: <{names[0]}> occurs {count} times where the schema '
                            f'allows {least} to {most or "unbounded"} at that place')
    if at < len(children):
        problems.append(f"{path}: <{children[at].tag}> is out of the schema's order or unknown")
    for child in children:
        unknown = set(child.attrib) - ATTRIBUTES.get(child.tag, set())
        if unknown:
            problems.append(f'{path}: <{child.tag}> has unknown attributes {sorted(unknown)}')
        text_only = child.tag not in ('export', 'description')
        if (text_only and len(child)) or not ((child.text or '').strip() or len(child)):
            problems.append(f'{path}: <{child.tag}> must hold text only')
    for tag, pattern in (('name', NAME), ('version', VERSION)):
        node = root.find(tag)
        if node is not None and not pattern.fullmatch((node.text or '').strip()):
            problems.append(f'{path}: <{tag}> {node.text!r} does not match {pattern.pattern}')
    for maintainer in root.findall('maintainer'):
        if not maintainer.get('email'):
            problems.append(f'{path}: <maintainer> {maintainer.text!r} has no email attribute')
    return problems


@pytest.fixture
def xmllint_reports_planted_errors(tmp_path):
    """Prove the check can fail: format 2, licence before maintainer, no version."""
    bad = tmp_path / 'package.xml'
    bad.write_text('<?xml version="1.0"?>\n<package format="2">\n  <name>demo</name>\n'
                   '  <description>d</description>\n  <license>Apache-2.0</license>\n'
                   '  <maintainer email="a@b.org">a</maintainer>\n</package>\n')
    problems = '\n'.join(manifest_problems(bad))
    for expected in ('xml-model', 'format="3"', '<version> occurs 0', '<maintainer> occurs 0'):
        assert expected in problems, problems


@pytest.mark.linter
@pytest.mark.parametrize('folder', ['.', 'msg_defs'])
def test_package_xml_is_format_3(xmllint_reports_planted_errors, folder):
    problems = manifest_problems(REPO / folder / 'package.xml')
    assert not problems, '\n'.join(problems)
    warnings = []
    package = parse_package(str(REPO / folder), warnings=warnings)
    assert package.package_format == 3
    assert not warnings, warnings
