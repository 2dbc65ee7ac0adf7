"""ament_python setup for rehab_description (installs the LOPES URDF to share/)."""
from glob import glob

from setuptools import find_packages, setup

package_name = 'rehab_description'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/urdf', glob('urdf/*.urdf')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Rehab stack maintainers',
    maintainer_email='rehab-stack@example.org',
    description='LOPES URDF and Pinocchio model wrapper (thesis App. A, App. B).',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={'console_scripts': []},
)
