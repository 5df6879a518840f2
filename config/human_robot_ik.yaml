# human_robot_ik: desired human arm pose (/human/arm_pose) -> 9 robot joint targets (/robot/joint_targets).
# Use: human_robot_ik --ros-args --params-file config/human_robot_ik.yaml
# All but patient_file may be changed while the node runs (validated; a bad value is refused with the reason).
human_robot_ik:
  ros__parameters:
    patient_file: ''                    # '' = config/patient_default.yaml; the robot is adjusted to this patient
    length_tolerance: 0.01              # [m] |E-S|, |W-E| may differ this much from the patient's segments
    min_elbow_flexion: 0.0872664626     # [rad] 5 deg: straighter elbows are singular (eq. 1's normal vanishes)
    vertical_cone: 0.0523598776         # [rad] 3 deg: an upper arm this close to vertical has no heading
    planar_reach_margin: 0.001          # [m] robot shoulder kept this far inside the reach of links a2, a3
    planar_branch: elbow_out            # elbow_out | elbow_in: branch of links a2-a3 when there is no previous target
    wrist_deviation_tolerance: 0.0174532925   # [rad] 1 deg of radial/ulnar hand deviation accepted (no joint for it)
    warn_period: 1.0                    # [s] at most one warning per kind of rejected pose in this time
