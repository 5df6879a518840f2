"""The package builds with colcon and installs the layout `ros2 run` relies on.

`ros2 run rehab_robot <name>` resolves the executable as
``ament_index_python.get_package_prefix('rehab_robot') / 'lib/rehab_robot/<name>'``; this test builds a copy of
the tree in a temporary colcon workspace and resolves every declared executable exactly that way.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from rehab_robot_entry_points import CONSOLE_SCRIPTS

REPO = Path(__file__).resolve().parent.parent
COLCON = Path(sys.executable).parent / 'colcon'
EXECUTABLES = [entry.split('=')[0].strip() for entry in CONSOLE_SCRIPTS]


def _source_files() -> list[str]:
    out = subprocess.run(['git', 'ls-files', '--cached', '--others', '--exclude-standard'],
                         cwd=REPO, check=True, capture_output=True, text=True).stdout
    return [line for line in out.splitlines() if line and (REPO / line).is_file()]


@pytest.fixture(scope='module')
def colcon_install(tmp_path_factory) -> Path:
    ws = tmp_path_factory.mktemp('colcon_ws')
    src = ws / 'src' / 'rehab_robot'
    for rel in _source_files():
        if rel.startswith(('bags/', 'test/')):
            continue
        (src / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / rel, src / rel)
    listed = subprocess.run([str(COLCON), 'list'], cwd=ws, capture_output=True, text=True, check=True)
    assert 'rehab_robot' in listed.stdout and '(ros.ament_python)' in listed.stdout, (
        f'colcon must see an ament_python package (a package.xml catkin_pkg rejects makes it plain '
        f'Python): {listed.stdout!r} {listed.stderr!r}')
    build = subprocess.run([str(COLCON), 'build', '--event-handlers', 'console_direct-'], cwd=ws,
                           capture_output=True, text=True)
    assert build.returncode == 0, f'colcon build failed:\n{build.stdout}\n{build.stderr}'
    return ws / 'install'


def _ros_env(install: Path) -> dict[str, str]:
    prefix = install / 'rehab_robot'
    env = dict(os.environ)
    # What `source install/setup.bash` would add for this package.
    env['AMENT_PREFIX_PATH'] = os.pathsep.join([str(prefix), env.get('AMENT_PREFIX_PATH', '')]).rstrip(os.pathsep)
    site = prefix / 'lib' / f'python{sys.version_info.major}.{sys.version_info.minor}' / 'site-packages'
    env['PYTHONPATH'] = os.pathsep.join([str(site), env.get('PYTHONPATH', '')]).rstrip(os.pathsep)
    return env


def _resolve_like_ros2_run(install: Path, name: str) -> tuple[Path, Path]:
    """(executable, share dir) found through ament_index_python, in a separate interpreter."""
    code = ('import sys\n'
            'from ament_index_python.packages import get_package_prefix, get_package_share_directory\n'
            'print(get_package_prefix("rehab_robot")); print(get_package_share_directory("rehab_robot"))\n')
    out = subprocess.run([sys.executable, '-c', code], env=_ros_env(install), capture_output=True,
                         text=True, check=True).stdout.split()
    prefix, share = Path(out[-2]), Path(out[-1])
    return prefix / 'lib' / 'rehab_robot' / name, share


def test_ament_index_resolves_the_package_to_the_colcon_install(colcon_install):
    exe, share = _resolve_like_ros2_run(colcon_install, EXECUTABLES[0])
    assert share == colcon_install / 'rehab_robot' / 'share' / 'rehab_robot'


@pytest.mark.parametrize('name', EXECUTABLES)
def test_every_declared_executable_resolves_like_ros2_run(colcon_install, name):
    exe, _ = _resolve_like_ros2_run(colcon_install, name)
    assert exe.is_file(), f'{name}: ros2 run would not find {exe}'
    assert os.access(exe, os.X_OK), f'{name}: {exe} is not executable'
    # The installed script must import its module from the install, not only from the source tree.
    probe = subprocess.run([str(exe), '--help'], env=_ros_env(colcon_install), cwd=colcon_install,
                           capture_output=True, text=True, timeout=60,
                           stdin=subprocess.DEVNULL)
    assert probe.returncode == 0, f'{exe} --help failed: {probe.stderr[-2000:]}'


def test_share_directory_holds_package_xml_config_and_urdf(colcon_install):
    _, share = _resolve_like_ros2_run(colcon_install, EXECUTABLES[0])
    assert (share / 'package.xml').is_file()
    configs = {p.name for p in (share / 'config').iterdir()}
    assert {'exo9_geometry.yaml', 'patient_default.yaml'} <= configs
    for rel in _source_files():
        if rel.startswith(('config/', 'urdf/')):
            assert (share / rel).is_file(), f'{rel} is not installed under share/rehab_robot'
    assert (share / 'urdf').is_dir()
