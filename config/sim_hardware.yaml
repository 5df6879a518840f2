# sim_hardware: the simulated exoskeleton + patient (rehab_robot/nodes/sim_hardware.py).
# Use: --ros-args --params-file config/sim_hardware.yaml (every parameter is read-only).
sim_hardware:
  ros__parameters:
    clock_mode: realtime        # realtime | lockstep (sim time on /clock; run every node with use_sim_time:=true)
    seed: 0                     # every random number (sensor noise, EMG, tremor phase)
    patient_file: ''            # '' = config/patient_default.yaml
    intent: following           # relaxed | following (pulls toward /human/arm_pose after calibration)
    strength: -1.0              # [0, 1] voluntary strength; -1 = the patient profile's
    calibration_seconds: 2.0    # [s] rest at the start: patient relaxed (EMG / force calibration window)
    command_timeout: 0.5        # [s, wall] no (matching) /joint_commands for this long -> zero torque
    hold_until_command: false     # realtime: hold at t = 0 until the first command (the session sets true)
    joint_state_rate: 500       # [Hz] /joint_states and /force/raw: 100, 200, 500 or 1000
    emg_block: 20               # [samples] per /emg/raw block at 2 kHz (20 = every 10 ms)
