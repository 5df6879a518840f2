# Patient profile: arm lengths [m] and masses [kg] (FEL paper Table 3.1 ranges), where the right
# shoulder sits in the robot's `world` frame [m], impairment, EMG thresholds [µV] if known.
name: default
side: right
upper_arm_length: 0.30
forearm_length: 0.26
upper_arm_mass: 1.90
forearm_mass: 1.30
shoulder_position: [-0.30, 0.30, 1.10]
strength: 0.8          # 0 relaxed .. 1 healthy: share of the task the patient drives voluntarily
spasticity: 0.0
tremor_amplitude: 0.0  # [rad]
emg_thresholds: {}     # empty: calibrate at rest at the start of each session
