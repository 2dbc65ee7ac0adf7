"""ament_python setup for rehab_session."""
from setuptools import find_packages, setup

package_name = 'rehab_session'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools', 'mcap', 'mcap-ros2-support', 'PyYAML'],
    zip_safe=True,
    maintainer='rehab maintainers',
    maintainer_email='maintainer@example.com',
    description='Session recorder (rosbag2-compatible MCAP), crash recovery and bag reader.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'session_recorder = rehab_session.nodes.session_recorder:main',
            'bag_recover = rehab_session.cli.recover:main',
            'bag_info = rehab_session.cli.bag_info:main',
            'bag_replay = rehab_session.nodes.bag_replay:main',
            'bag_analyze = rehab_session.cli.analyze:main',
        ],
    },
)
