"""ament_python setup for rehab_sim."""
from glob import glob

from setuptools import find_packages, setup

package_name = 'rehab_sim'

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
    description='Simulated knee orthosis and LOPES exoskeleton (MuJoCo) that stand in for real drivers.',
    license='Apache-2.0',
    entry_points={'console_scripts': [
        'knee_sim = rehab_sim.nodes.knee_sim:main',
        'lopes_sim = rehab_sim.nodes.lopes_sim:main',
    ]},
)
