"""ament_python setup for rehab_control."""
from glob import glob

from setuptools import find_packages, setup

package_name = 'rehab_control'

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
    description='Knee assistance, SEA torque control, impedance and VMC controllers, passivity tools.',
    license='Apache-2.0',
    entry_points={'console_scripts': [
        'knee_assistance = rehab_control.nodes.knee_assistance:main',
        'sea_torque_controller = rehab_control.nodes.sea_torque_controller:main',
        'joint_impedance = rehab_control.nodes.joint_impedance:main',
        'vmc = rehab_control.nodes.vmc:main',
    ]},
)
