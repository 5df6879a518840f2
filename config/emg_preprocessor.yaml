# emg_preprocessor defaults (ros2 run rehab_robot emg_preprocessor --ros-args --params-file this).
# Ranges are enforced at start and on every change (a bad value is refused with the reason).
emg_preprocessor:
  ros__parameters:
    patient_file: ''            # '' = config/patient_default.yaml; its emg_thresholds skip calibration
    muscles_file: ''            # '' = config/emg_muscles.yaml (channel order, movement → muscles)
    calibration_seconds: 2.0    # [s] rest at the start of the session, [0.5, 600] (≥ window + 1.1 s)
    sample_rate: 2000.0         # [Hz] /emg/raw sampling, [200, 20000]; blocks with another dt_ns are dropped
    envelope_window: 0.1        # [s] RMS window T of eq. 21, [0.01, 1]
    notch_hz: 0.0               # [Hz] mains notch: 0 (none), 50 or 60 (must equal mains_hz when set)
    mains_hz: 50.0              # [Hz] mains frequency for the hum detector: 50 or 60
    threshold_k: 5.0            # [-] T = max(mean + k·std, 1.5·mean) of the rest envelope, [0, 50]
    off_fraction: 0.8           # [-] hysteresis: off below off_fraction·T, [0.05, 1]
    min_on_time: 0.1            # [s] shortest trigger on period, [0, 10]
    min_off_time: 0.05          # [s] shortest trigger off period, [0, 10]
    full_scale: 5000.0          # [µV] amplifier range ± (rail fault), [1, 1e7]
    thresholds: ''              # 'channel=µV,…' for all 8 channels to skip calibration; '' = none
    max_gap: 0.1                # [s] gaps up to this are processed as contiguous; longer reset the stream
