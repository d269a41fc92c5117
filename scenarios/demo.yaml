# The qvsim demo (qvsim run scenarios/demo.yaml): a tumbling smallsat detumbles with three
# reaction wheels, then slews to and holds an inertial target attitude. Sun sensor and
# magnetometer at 1 Hz feed the vi-s estimator; the controller runs at 10 Hz on its estimate.
# Schema: scenarios/README.md, "Simulation scenarios".
seed: 42
duration_s: 300
spacecraft:
  inertia_kg_m2: [10, 12, 8]
  wheels:                                   # in this order in every ActuatorCommand
    x: {axis_B: [1, 0, 0], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
    y: {axis_B: [0, 1, 0], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
    z: {axis_B: [0, 0, 1], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
initial:
  q_BN: [0, 0, 0, 1]
  omega_BN_B_rad_s: [0.05, -0.04, 0.03]     # |H| = 0.73 N m s for the wheels to take up
  wheel_momenta_N_m_s: [0, 0, 0]
dynamics:
  tick_s: 0.01
  lockstep: true
  real_time_factor: 0                       # as fast as possible (lockstep paces the loop)
  stale_command_timeout_s: 0.5
  status_period_s: 1
  lockstep_timeout_s: 10
  # TruthState every 10 ticks (0.1 s: the controller's and the estimator's period, a tenth of the
  # sensors'), not every tick: the per-tick state traffic was most of a distributed run's CPU
  # (docs/performance.md, "Distributed pipeline"). Every tick is still stepped and hashed.
  state_publish_every_ticks: 10
sensors:
  vectors:
    sun: {sensor_id: 1, r_N: [1, 0, 0], sigma: 0.001, period_s: 1}
    mag: {sensor_id: 2, r_N: [0.5, 0.8660254037844386, 0], sigma: 0.003, period_s: 1}   # 60° from the sun
  gyro: {enabled: false, period_s: 0.1, sigma_v_rad_s: 1.0e-4, sigma_u_rad_s2: 1.0e-6}
estimator:
  filter: vi-s
  process_noise_q_w: 1.0e-6                 # rad²/s³: covers the control torques the torque-free model lacks
  h_max_s: 0.1
  max_lag_s: 2
  sigma_omega0_rad_s: 0.05
  output_period_s: 0.1
  deadline_s: 1
controller:
  period_s: 0.1
  use_truth: false
  detumble_gain_N_m_s: 1.0
  detumble_exit_rate_rad_s: 0.01
  target_q_RN: [0.2, -0.3, 0.4, 0.8426149773176358]
  pointing_k_N_m: 0.3
  pointing_p_N_m_s: 2.0
  max_slew_rate_rad_s: 0.02
  stale_estimate_timeout_s: 2
