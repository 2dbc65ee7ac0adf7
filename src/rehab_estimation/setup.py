"""ament_python setup for rehab_estimation."""
from glob import glob

from setuptools import find_packages, setup

package_name = 'rehab_estimation'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Rehab stack maintainers',
    maintainer_email='rehab-stack@example.org',
    description='Adaptive-oscillator movement estimation (report ch. 2-3).',
    license='Apache-2.0',
    entry_points={'console_scripts': [
        'adaptive_oscillator = rehab_estimation.nodes.adaptive_oscillator:main',
    ]},
)
