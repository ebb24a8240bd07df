# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""package.xml check (stand-in for ament_xmllint, which has no PyPI wheel).

ament_xmllint validates every XML file against the schema named in its ``xml-model``
processing instruction (for package.xml: REP 149 / package_format3.xsd). Offline, this test
checks that every XML file is well formed and checks package.xml against the structure of the
format-3 schema: element order, required elements and attributes, allowed children, name and
version syntax, maintainer e-mail, and dependency attributes. It also checks that the version
in package.xml, setup.py and ``uvms_sim_ros.__version__`` agree.
"""

import ast
from pathlib import Path
import re
import xml.etree.ElementTree as ET

import pytest

REPO = Path(__file__).resolve().parents[1]
SKIP_PARTS = {'.venv', '.git', 'build', 'install', 'log', 'out', '__pycache__'}

DEPENDENCY_TAGS = {
    'build_depend', 'build_export_depend', 'buildtool_depend', 'buildtool_export_depend',
    'exec_depend', 'depend', 'doc_depend', 'test_depend', 'conflict', 'replace',
    'group_depend', 'member_of_group',
}
DEPENDENCY_ATTRS = {'version_lt', 'version_lte', 'version_eq', 'version_gte', 'version_gt',
                    'condition'}
# format 3 sequence: name, version, description, maintainer+, license+, url*, author*,
# (dependencies)*, export?
ORDER = ['name', 'version', 'description', 'maintainer', 'license', 'url', 'author',
         'dependency', 'export']
EMAIL_RE = re.compile(r'^[-a-zA-Z0-9_%+]+(\.[-a-zA-Z0-9_%+]+)*@[-a-zA-Z0-9%]+'
                      r'(\.[-a-zA-Z0-9%]+)*\.[a-zA-Z]{2,}$')
NAME_RE = re.compile(r'^[a-z][a-z0-9_]*$')  # REP 144
VERSION_RE = re.compile(r'^(0|[1-9][0-9]*)\.(0|[1-9][0-9]*)\.(0|[1-9][0-9]*)$')


def package_xml_problems(text):
    """Return the list of format-3 violations in the package.xml content ``text``."""
    problems = []
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        return [f'not well formed: {exc}']
    if root.tag != 'package':
        return [f'root element is <{root.tag}>, expected <package>']
    if root.get('format') != '3':
        problems.append(f'<package format="{root.get("format")}">: expected format="3"')
    extra = set(root.attrib) - {'format'}
    if extra:
        problems.append(f'unknown <package> attributes: {sorted(extra)}')

    last = -1
    counts = {}
    for child in root:
        if not isinstance(child.tag, str):
            continue  # comments / processing instructions
        key = 'dependency' if child.tag in DEPENDENCY_TAGS else child.tag
        if key not in ORDER:
            problems.append(f'unknown element <{child.tag}>')
            continue
        pos = ORDER.index(key)
        if pos < last:
            problems.append(f'<{child.tag}> is out of order (format 3 order: '
                            f'{", ".join(ORDER)})')
        last = max(last, pos)
        counts[key] = counts.get(key, 0) + 1
        text_value = (child.text or '').strip()
        if key not in ('export',) and not text_value:
            problems.append(f'<{child.tag}> is empty')
        if key == 'dependency':
            bad = set(child.attrib) - DEPENDENCY_ATTRS
            if bad:
                problems.append(f'<{child.tag}>{text_value}: unknown attributes {sorted(bad)}')
        elif key == 'maintainer':
            email = child.get('email', '')
            if not EMAIL_RE.match(email):
                problems.append(f'<maintainer> needs a valid email attribute, got {email!r}')
        elif key == 'name' and not NAME_RE.match(text_value):
            problems.append(f'<name>{text_value}</name> violates REP 144 ([a-z][a-z0-9_]*)')
        elif key == 'version' and not VERSION_RE.match(text_value):
            problems.append(f'<version>{text_value}</version> is not MAJOR.MINOR.PATCH')
    for key, low, high in (('name', 1, 1), ('version', 1, 1), ('description', 1, 1),
                           ('maintainer', 1, None), ('license', 1, None), ('export', 0, 1)):
        n = counts.get(key, 0)
        if n < low or (high is not None and n > high):
            problems.append(f'<{key}> appears {n} times')
    return problems


def read_package_xml():
    """Return the parsed package.xml root."""
    return ET.parse(REPO / 'package.xml').getroot()


def setup_py_version():
    """Return the literal ``version=`` passed to setup() in setup.py."""
    tree = ast.parse((REPO / 'setup.py').read_text(encoding='utf-8'))
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, 'id', None) == 'setup':
            for kw in node.keywords:
                if kw.arg == 'version':
                    return ast.literal_eval(kw.value)
    raise AssertionError('setup.py: no literal version= in setup()')


@pytest.mark.linter
@pytest.mark.xmllint
def test_xml_files_well_formed():
    files = [p for p in sorted(REPO.rglob('*.xml'))
             if not SKIP_PARTS & set(p.relative_to(REPO).parts)]
    assert REPO / 'package.xml' in files
    for path in files:
        try:
            ET.parse(path)
        except ET.ParseError as exc:
            pytest.fail(f'{path.relative_to(REPO)} is not well-formed XML: {exc}')


@pytest.mark.linter
@pytest.mark.xmllint
def test_package_xml_format3():
    text = (REPO / 'package.xml').read_text(encoding='utf-8')
    assert 'package_format3.xsd' in text, 'package.xml should name the format-3 schema'
    problems = package_xml_problems(text)
    assert not problems, 'package.xml:\n' + '\n'.join(problems)


@pytest.mark.xmllint
def test_package_xml_content():
    root = read_package_xml()
    assert root.findtext('name') == 'uvms_sim_ros'
    assert root.findtext('license') == 'Apache-2.0'
    assert root.findtext('export/build_type') == 'ament_python'
    exec_deps = {e.text for e in root.findall('exec_depend')}
    for dep in ('rclpy', 'std_msgs', 'geometry_msgs', 'sensor_msgs', 'nav_msgs',
                'rosgraph_msgs', 'std_srvs', 'python3-numpy', 'python3-scipy', 'python3-yaml',
                'python3-matplotlib'):
        assert dep in exec_deps, f'missing <exec_depend>{dep}</exec_depend>'
    test_deps = {e.text for e in root.findall('test_depend')}
    assert {'ament_copyright', 'ament_flake8', 'ament_pep257', 'ament_xmllint',
            'python3-pytest'} <= test_deps


def test_versions_agree():
    import uvms_sim_ros

    xml_version = read_package_xml().findtext('version')
    assert setup_py_version() == xml_version == uvms_sim_ros.__version__


def test_checker_detects_violations():
    good = (REPO / 'package.xml').read_text(encoding='utf-8')
    assert package_xml_problems(good) == []
    assert package_xml_problems('<package format="3"><name>x</name>') != []  # not well formed
    assert any('format="3"' in p for p in
               package_xml_problems(good.replace('format="3"', 'format="2"')))
    swapped = good.replace('<license>Apache-2.0</license>', '').replace(
        '<name>uvms_sim_ros</name>', '<name>uvms_sim_ros</name><license>Apache-2.0</license>')
    assert any('out of order' in p for p in package_xml_problems(swapped))
    assert any('email' in p for p in package_xml_problems(
        re.sub(r'email="[^"]*"', 'email="nobody"', good)))
    assert any('unknown element' in p for p in package_xml_problems(
        good.replace('</package>', '<bogus/></package>')))
    assert any('REP 144' in p for p in package_xml_problems(
        good.replace('<name>uvms_sim_ros</name>', '<name>UVMS-sim</name>')))
