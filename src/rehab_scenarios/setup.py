"""ament_python setup for rehab_scenarios."""
from setuptools import find_packages, setup

package_name = 'rehab_scenarios'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Rehab stack maintainers',
    maintainer_email='rehab-stack@example.org',
    description='Scenario runner, session metrics and plots.',
    license='Apache-2.0',
    entry_points={'console_scripts': [
        'scenario = rehab_scenarios.runner:main',
    ]},
)
