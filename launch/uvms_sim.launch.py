# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Launch the UVMS simulator, optionally with RViz showing the vehicle and the arm.

    ros2 launch uvms_sim_ros uvms_sim.launch.py
    ros2 launch uvms_sim_ros uvms_sim.launch.py namespace:=uvms2 frame_prefix:=uvms2/
        publish_clock:=false rviz:=false     (one command line)

Arguments: ``namespace`` (of the node and its relative topics), ``params_file`` (a ROS 2
parameter file, default the installed ``msg_configs/uvms_sim.params.yaml``),
``frame_prefix`` (``node.frame_prefix``), ``publish_clock`` (``node.publish_clock``; false
for every simulator but one in a graph), ``clock_topic`` (where this simulator's /clock goes,
e.g. ``/uvms2/clock``), ``rviz`` (start RViz with ``viz/uvms.rviz``, following simulation
time). docs/VISUALIZATION.md.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def generate_launch_description():
    """Return the simulator node and, with ``rviz:=true``, RViz on simulation time."""
    share = get_package_share_directory('uvms_sim_ros')
    args = [
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the simulator node'),
        DeclareLaunchArgument('params_file',
                              default_value=os.path.join(share, 'msg_configs',
                                                         'uvms_sim.params.yaml'),
                              description='ROS 2 parameter file (model.* and node.*)'),
        DeclareLaunchArgument('frame_prefix', default_value='',
                              description='node.frame_prefix, e.g. uvms2/'),
        DeclareLaunchArgument('publish_clock', default_value='true',
                              description='node.publish_clock'),
        DeclareLaunchArgument('clock_topic', default_value='/clock',
                              description='remap /clock, e.g. /uvms2/clock'),
        DeclareLaunchArgument('rviz', default_value='true',
                              description='start RViz with the uvms_sim_ros configuration'),
    ]
    sim = Node(
        package='uvms_sim_ros', executable='uvms_sim', name='uvms_sim',
        namespace=LaunchConfiguration('namespace'), output='screen',
        parameters=[LaunchConfiguration('params_file'),
                    {'node.frame_prefix': LaunchConfiguration('frame_prefix'),
                     'node.publish_clock': ParameterValue(LaunchConfiguration('publish_clock'),
                                                          value_type=bool)}],
        remappings=[('/clock', LaunchConfiguration('clock_topic'))])
    rviz = Node(
        package='rviz2', executable='rviz2', name='rviz2', output='screen',
        namespace=LaunchConfiguration('namespace'),
        arguments=['-d', os.path.join(share, 'viz', 'uvms.rviz')],
        parameters=[{'use_sim_time': True}],
        remappings=[('/clock', LaunchConfiguration('clock_topic'))],
        condition=IfCondition(LaunchConfiguration('rviz')))
    return LaunchDescription([*args, sim, rviz])
