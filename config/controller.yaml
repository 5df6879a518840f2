# Parameters of the controller node (rehab_robot/nodes/controller.py; `controller --help` lists them
# with their ranges). Use: controller --ros-args --params-file config/controller.yaml
# Gains, limits and hold numbers not listed here are the core's defaults (core/control_defaults.py).
controller:
  ros__parameters:
    mode: passive                 # passive | active: the mode after the calibration window
    emg_trigger: true             # active mode gated by /emg/trigger (eq. 23); false: every movement on
    follow_arm: true              # active mode: all 9 joints follow the IK of the arm pose the gated joints describe
    patient_file: ''              # patient profile ('' = config/patient_default.yaml): shoulder, segment lengths
    calibration_seconds: 2.0      # [s of graph time] start-up hold (EMG rest, force tare) from the first /joint_states
    joint_state_timeout: 0.05     # [s wall] watchdog: /joint_states older than this -> protective stop
    interaction_timeout: 0.05     # [s] /force/interaction_torque older than this -> protective stop
    targets_timeout: 0.1          # [s] /robot/joint_targets older than this (passive mode) -> protective stop
    triggers_timeout: 0.1         # [s] /emg/trigger older than this (active mode) -> protective stop
    watchdog_period: 0.01         # [s wall] steady-clock watchdog period
    gain_scale: 1.0               # [1] factor on the pole-placement PID gains
    # [N/m | N·m/rad] impedance stiffness K per joint, joint1 … joint9 (eqs. 20, 23)
    impedance_stiffness: [2000.0, 40.0, 40.0, 40.0, 40.0, 20.0, 20.0, 5.0, 5.0]
    status_rate: 10.0             # [Hz] /controller/status (also on every change)
    lockstep_timeout: 0.25        # [s wall] lockstep: answer without a missing input after this long
    targets_period: 0.01          # [s] lockstep: /robot/joint_targets at multiples of this
    command_subscribers: 1        # lockstep: matched /joint_commands subscribers before the first answer
    triggers_period: 0.01         # [s] lockstep: /emg/trigger at multiples of this
    triggers_offset: 0.01         # [s] lockstep: stamp of the first /emg/trigger (blocks stamped at their end)
