# Copyright 2026 The aeq_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Install aeq_ros as an ament_python package (colcon) or into a venv (pip)."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'aeq_ros'
setup(
    name=package_name,
    version='0.1.0',  # the same as in package.xml (test_package_files checks)
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/msg_configs', sorted(glob('msg_configs/*.yaml'))),
        ('share/' + package_name + '/msg_configs/scenes', sorted(glob('msg_configs/scenes/*'))),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='The aeq_ros Authors',
    maintainer_email='aeq-ros@example.com',
    description='Path planning on grid maps by AEQ, Q-learning and SARSA, as ROS 2 nodes.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'gridmap = aeq_ros.nodes.console:gridmap',
            'learner = aeq_ros.nodes.console:learner',
            'planner = aeq_ros.nodes.console:planner',
            'monitor = aeq_ros.nodes.console:monitor',
            'recorder = aeq_ros.nodes.console:recorder',
            'bringup = aeq_ros.nodes.console:bringup',
            'experiment = aeq_ros.experiment:main',
            'report = aeq_ros.report:main',
        ],
    },
)
