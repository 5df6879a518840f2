# circle_trajectory: the session's task (circle drawing or minimum-jerk reaches) as desired human arm poses.
# Use: circle_trajectory --ros-args --params-file config/circle_trajectory.yaml
# Every parameter is read-only (fixed for a session) and checked at start. Lengths in m, times in s, angles in rad.
circle_trajectory:
  ros__parameters:
    task: circle                    # circle | reach
    patient_file: ''                # '' = config/patient_default.yaml (arm lengths, shoulder position)
    wait_for_robot: false           # real time: start the task when /robot_description (the robot) is up
    diameter: 0.24                  # [m] circle in the frontal (x-z) plane (paper: 24 cm)
    depth: 0.45                     # [m] circle centre in front of the shoulder, at shoulder height
    centre_offset: [0.0, 0.0, 0.0]  # [m] moves the centre by (x, y, z); write floats
    period: 8.0                     # [s] per lap at cruise speed (reach: one trial out and back)
    laps: 1                         # laps (reach: trials)
    ramp_time: 2.0                  # [s] circle: minimum-jerk speed ramp at start and stop
    rate: 100.0                     # [Hz] stamps are multiples of 1/rate; the lockstep controller expects 100
    clockwise: true                 # as the patient sees it (paper: clockwise)
    elbow: fixed_swivel             # fixed_swivel (every lap the same) | minimum_movement (paper's passive mode; drifts)
    swivel: 0.0                     # [rad] elbow swivel about the shoulder-wrist axis (0 = elbow lowest)
    reach_start: [0.0, 0.30, -0.15] # [m] reach: start/return point of the wrist, from the shoulder
    reach_end: [0.10, 0.45, 0.05]   # [m] reach: far point of the wrist, from the shoulder
    calibration_seconds: 2.0        # [s] rest at the start (same value in every node); the task starts 0.5 s later
