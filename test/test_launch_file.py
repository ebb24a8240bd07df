# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The launch file and the viewer set-ups, checked without ``launch`` (not installed here).

The launch file is parsed, not run: it must import only launch APIs, start executables that
exist, set parameters the node declares, and point at files that are installed.
"""

import ast
import json
from pathlib import Path
import re

from uvms_sim_ros.sim.config import NODE_SCHEMA_BY_NAME
import yaml

REPO = Path(__file__).resolve().parents[1]
LAUNCH = REPO / 'launch' / 'uvms_sim.launch.py'
ALLOWED_IMPORTS = ('launch', 'launch_ros', 'ament_index_python', 'os')


def _tree():
    return ast.parse(LAUNCH.read_text(), filename=str(LAUNCH))


def _calls(tree, name):
    return [n for n in ast.walk(tree) if isinstance(n, ast.Call)
            and getattr(n.func, 'id', getattr(n.func, 'attr', None)) == name]


def _kw(call, key):
    for kw in call.keywords:
        if kw.arg == key:
            return kw.value
    return None


def test_launch_file_imports_only_launch_apis_and_defines_the_entry_point():
    tree = _tree()
    modules = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            modules.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            modules.add(node.module)
    assert modules and all(m.split('.')[0] in ALLOWED_IMPORTS for m in modules), modules
    assert any(isinstance(n, ast.FunctionDef) and n.name == 'generate_launch_description'
               for n in tree.body)


def test_launch_file_starts_existing_executables_with_declared_parameters():
    tree = _tree()
    scripts = re.findall(r"'(\w+) = uvms_sim_ros", (REPO / 'setup.py').read_text())
    nodes = {_kw(c, 'package').value: _kw(c, 'executable').value for c in _calls(tree, 'Node')}
    assert nodes == {'uvms_sim_ros': 'uvms_sim', 'rviz2': 'rviz2'}
    assert nodes['uvms_sim_ros'] in scripts
    names = [k.value for d in ast.walk(tree) if isinstance(d, ast.Dict) for k in d.keys
             if isinstance(k, ast.Constant)]
    node_params = [n for n in names if n.startswith('node.')]
    assert node_params, 'the launch file sets node parameters'
    for name in node_params:
        assert name[len('node.'):] in NODE_SCHEMA_BY_NAME, f'{name} is not a node parameter'
    declared = {_kw(c, 'name').value if _kw(c, 'name') else c.args[0].value
                for c in _calls(tree, 'DeclareLaunchArgument')}
    used = {c.args[0].value for c in _calls(tree, 'LaunchConfiguration')}
    assert used == declared == {'namespace', 'params_file', 'frame_prefix', 'publish_clock',
                                'clock_topic', 'rviz'}


def test_launch_file_names_installed_files():
    text = LAUNCH.read_text()
    assert "'msg_configs'" in text and "'uvms_sim.params.yaml'" in text
    assert (REPO / 'msg_configs' / 'uvms_sim.params.yaml').is_file()
    assert "'viz', 'uvms.rviz'" in text and (REPO / 'viz' / 'uvms.rviz').is_file()
    setup = (REPO / 'setup.py').read_text()
    for folder in ('launch', 'viz', 'urdf', 'msg_configs'):
        assert f"tree_data_files('{folder}'" in setup


def test_viewer_configurations_name_the_node_topics():
    rviz = yaml.safe_load((REPO / 'viz' / 'uvms.rviz').read_text())
    manager = rviz['Visualization Manager']
    assert manager['Global Options']['Fixed Frame'] == 'world'
    displays = {d['Class']: d for d in manager['Displays']}
    model = displays['rviz_default_plugins/RobotModel']['Description Topic']
    assert model['Value'] == 'robot_description'
    assert model['Durability Policy'] == 'Transient Local'
    assert displays['rviz_default_plugins/MarkerArray']['Topic']['Value'] == 'markers'
    layout = json.loads((REPO / 'viz' / 'uvms.foxglove.json').read_text())
    panels = layout['configById']
    three_d = next(v for k, v in panels.items() if k.startswith('3D!'))
    assert three_d['layers']['urdf']['topic'] == '/robot_description'
    assert '/markers' in three_d['topics']

    def leaves(node):
        if isinstance(node, str):
            return {node}
        return leaves(node['first']) | leaves(node['second'])
    assert leaves(layout['layout']) == set(panels)
