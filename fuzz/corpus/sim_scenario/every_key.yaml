seed: 7
duration_s: 300
spacecraft:
  inertia_kg_m2: [10, 12, 8, 0.1, -0.2, 0.05]
  wheels:
    x: {axis_B: [1, 0, 0], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
    y: {axis_B: [0, 1, 0], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
    z: {axis_B: [0, 0, 1], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.5}
    skew: {axis_B: [0.5773502691896258, 0.5773502691896258, 0.5773502691896258], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
  damper: {inertia_kg_m2: 0.2, damping_N_m_s: 1.0}
  torque_disturbance_N_m: {offset: [1e-6, 0, -2e-6], amplitude: [1e-6, 1e-6, 0], frequency_rad_s: [0.001, 0.001, 0], phase_rad: [0, 1.5, 0]}
initial:
  q_BN: [0, 0, 0.7071, 0.7071]
  omega_BN_B_rad_s: [0.05, -0.04, 0.03]
  wheel_momenta_N_m_s: [0.1, 0, -0.2, 0]
  omega_DN_B_rad_s: [0.05, -0.04, 0.03]
dynamics:
  tick_s: 0.01
  lockstep: true
  real_time_factor: 0
  stale_command_timeout_s: 0.5
  status_period_s: 1
  lockstep_timeout_s: 30
  monitor_state_readers: 1
  monitor_estimate_readers: 1
  monitor_measurement_readers: 1
  monitor_command_readers: 1
  checkpoint_every_ticks: 1000
  disturbance_torque: {angular_acceleration_psd_rad2_s3: 1.0e-10}
sensors:
  vectors:
    sun: {sensor_id: 1, r_N: [1, 0, 0], sigma: 0.005, bias_B: [0.001, 0, 0], misalignment_rad: [0.001, 0, 0], period_s: 1}
    mag: {sensor_id: 2, r_N: [0.5, 0.8660254037844386, 0], sigma: 0.01, period_s: 0.5}
  gyro: {enabled: true, period_s: 0.1, sigma_v_rad_s: 1e-4, sigma_u_rad_s2: 1e-6, initial_bias_B_rad_s: [1e-3, 0, -1e-3]}
estimator:
  filter: ekf-ds
  process_noise_q_w: 1e-10
  h_max_s: 0.1
  max_lag_s: 2
  sigma_omega0_rad_s: 0.01
  output_period_s: 0.1
  deadline_s: 1.0
controller:
  period_s: 0.1
  use_truth: false
  detumble_gain_N_m_s: 1.0
  detumble_exit_rate_rad_s: 0.01
  target_q_RN: [0, 0, 0.3826834323650898, 0.9238795325112867]
  pointing_k_N_m: 0.5
  pointing_p_N_m_s: 3
  max_slew_rate_rad_s: 0.03
  stale_estimate_timeout_s: 2
supervision: {restart: on_failure, max_restarts: 2, backoff_s: 0.5, backoff_max_s: 4}
recording: {compression: lz4}
faults:
  kill_sensors: {type: kill, target: sensors, at_s: 10, restart_after_s: 1}
  pause_estimator: {type: pause, target: estimator, at_s: 20, duration_s: 2}
