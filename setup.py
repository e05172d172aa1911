"""ament_python package definition of fikm_ros (also installable with pip into a venv)."""
import os

from setuptools import find_packages, setup

PACKAGE = 'fikm_ros'


def tree(folder: str) -> list[tuple[str, list[str]]]:
    """Return data_files entries installing every file below folder into share/fikm_ros."""
    entries = []
    for root, _dirs, files in os.walk(folder):
        paths = [os.path.join(root, f) for f in sorted(files)]
        if paths:
            entries.append((os.path.join('share', PACKAGE, root), paths))
    return entries


setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml', 'LICENSE']),
        *tree('config'),
        *tree('bags'),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='fikm_ros developers',
    maintainer_email='dev@fikm-ros.invalid',
    description='Teleoperation IK by the Fuzzy Inverse Kinematic Mapping of Xu and Nechyba.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'fikm = fikm_ros.cli.main:main',
            'fikm_node = fikm_ros.nodes.fikm_node:main',
            'sim_arm_node = fikm_ros.nodes.sim_arm_node:main',
            'target_player = fikm_ros.nodes.target_player:main',
            'fikm_view = fikm_ros.nodes.fikm_view:main',
        ],
    },
)
