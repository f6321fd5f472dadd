"""ament_python package definition; also a plain pip-installable Python package."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'suspension_ros'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/config', glob('config/*.yaml')),
        (f'share/{PACKAGE}/config/roads', glob('config/roads/*.csv')),
        (f'share/{PACKAGE}/launch', glob('launch/*.launch.*')),
    ],
    install_requires=['setuptools', 'numpy', 'scipy', 'PyYAML', 'rosbags', 'matplotlib'],
    # Not zip-safe: modules use __file__ (launching/share.py falls back to the source tree).
    zip_safe=False,
    maintainer='suspension_ros maintainers',
    maintainer_email='maintainers@suspension-ros.invalid',
    description='Active vehicle suspension for ROS 2: nodes at 1 kHz, bags, offline analysis.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'suspension-sim = suspension_ros.cli.sim:main',
            'suspension-analyze = suspension_ros.cli.analyze:main',
            'suspension-sweep = suspension_ros.cli.sweep:main',
            'suspension-study = suspension_ros.cli.study:main',
            'suspension-params = suspension_ros.cli.params:main',
            'suspension-launch = suspension_ros.cli.launch:main',
            'suspension-benchmark = suspension_ros.cli.benchmark:main',
            'suspension-reproduce = suspension_ros.cli.reproduce:main',
            'suspension-bag-recover = suspension_ros.cli.bag_recover:main',
            'suspension-speed-bag = suspension_ros.cli.speed_bag:main',
            'suspension-tune = suspension_ros.cli.tune:main',
            'road_generator = suspension_ros.nodes.road_generator:main',
            'quarter_car_plant = suspension_ros.nodes.quarter_car_plant:main',
            'full_car_plant = suspension_ros.nodes.full_car_plant:main',
            'vehicle_controller = suspension_ros.nodes.vehicle_controller:main',
            'actuator = suspension_ros.nodes.actuator:main',
            'controller = suspension_ros.nodes.controller:main',
            'bag_recorder = suspension_ros.nodes.bag_recorder:main',
            'bag_player = suspension_ros.nodes.bag_player:main',
            'suspension_loop = suspension_ros.nodes.suspension_loop:main',
        ],
    },
)
