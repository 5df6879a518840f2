# force_sensor_driver defaults (ros2 run rehab_robot force_sensor_driver --ros-args --params-file this).
# Calibration of the four strain-gauge bridges, in the order
# upper_arm_flexion, upper_arm_abduction, forearm_flexion, forearm_rotation:
# force [N] = gain [N/V] · (raw [V] − offset [V]); the rest offset (the cuffs' weight, strap preload)
# is removed by the tare over the first calibration_seconds of the session.
force_sensor_driver:
  ros__parameters:
    calibration_seconds: 2.0          # [s] rest window for the tare, [0.1, 600]
    sample_rate: 500.0                # [Hz] bridge sampling, [10, 10000]; other dt_ns are dropped
    cutoff: 20.0                      # [Hz] 2nd-order Butterworth low-pass (group delay ≈ 11 ms)
    gains: [20.0, 20.0, 20.0, 20.0]   # [N/V] (20 N/V: ±196 N inside a ±10 V amplifier)
    offsets: [0.0, 0.0, 0.0, 0.0]     # [V] bridge output at zero force
    rated_force: 150.0                # [N] beyond: OVERLOAD (status ERROR; still used in τ)
    rail: 10.0                        # [V] amplifier limit ±; at 98 % of it: SATURATED (left out of τ)
    rest_tolerance: 2.0               # [N] largest force std accepted as rest during the tare
    max_joint_state_age: 0.05         # [s] oldest joint state usable for the Jacobians of a force sample
    wrench_decimation: 1              # publish /force/<sensor> every k-th sample (τ at every sample)
