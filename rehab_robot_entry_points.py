"""The package's executables, in one list (read by setup.py and by the install-layout test).

Each entry is 'name = module:function'. Nodes are added here as they land; `ros2 run rehab_robot
<name>` finds them under lib/rehab_robot after `colcon build`.
"""

CONSOLE_SCRIPTS = [
    'rehab-robot = rehab_robot.cli:main',
    'session_recorder = rehab_robot.nodes.session_recorder:main',
    'bag_player = rehab_robot.nodes.bag_player:main',
    'sim_hardware = rehab_robot.nodes.sim_hardware:main',
    'emg_preprocessor = rehab_robot.nodes.emg_preprocessor:main',
    'force_sensor_driver = rehab_robot.nodes.force_sensor_driver:main',
    'human_robot_ik = rehab_robot.nodes.human_robot_ik:main',
    'circle_trajectory = rehab_robot.nodes.circle_trajectory:main',
    'controller = rehab_robot.nodes.controller:main',
]
