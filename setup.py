# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""ament_python package artplan_ros: the core library, the nodes and the artplan CLI."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'artplan_ros'
NODES = ['world', 'vision', 'planner', 'recognizer', 'recorder', 'bringup', 'replay', 'live']

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(include=[PACKAGE, f'{PACKAGE}.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/config', glob('config/*.yaml') + glob('config/*.xml')),
        (f'share/{PACKAGE}/config/scenarios', glob('config/scenarios/*.yaml')),
        (f'share/{PACKAGE}/launch', glob('launch/*.launch.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='artplan_ros maintainers',
    maintainer_email='maintainers@artplan.dev',
    description='Robot planning by reinforcement learning and a shadowed fuzzy ART network.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [f'{n} = {PACKAGE}.nodes.{n}:main' for n in NODES]
        + [f'artplan = {PACKAGE}.cli:main'],
    },
)
