"""ament_python package setup for rehab_robot (colcon build, pip install -e . both work)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'rehab_robot'

# Executables: `ros2 run rehab_robot <name>` resolves lib/rehab_robot/<name> (see setup.cfg).
# rehab_robot.entry_points is the single list; tests check every one resolves after colcon build.
from rehab_robot_entry_points import CONSOLE_SCRIPTS  # noqa: E402

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    py_modules=['rehab_robot_entry_points'],
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', sorted(glob('config/*.*'))),
        ('share/' + PACKAGE + '/urdf', sorted(glob('urdf/*.urdf'))),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='rehab_robot maintainers',
    maintainer_email='maintainers@rehab-robot.org',
    description='ROS 2 control stack for upper-limb rehabilitation robots',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={'console_scripts': CONSOLE_SCRIPTS},
)
