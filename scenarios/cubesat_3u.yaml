# A 3U CubeSat (4 kg, 10 x 10 x 34 cm, long axis z) detumbles after deployment with three small
# reaction wheels, then slews to and holds the demo's inertial target attitude. Sun sensor and
# magnetometer at 1 Hz and a MEMS-class gyro at 10 Hz feed the gyro-driven MEKF; the controller
# runs at 10 Hz on its estimate. The gains are the demo's scaled by the inertia (about 1/250), so
# the loop has the demo's time constants. Schema: scenarios/README.md, "Simulation scenarios".
seed: 7
duration_s: 300
spacecraft:
  inertia_kg_m2: [0.042, 0.040, 0.012]      # a uniform 4 kg 3U box has diag(0.042, 0.042, 0.007);
                                            # wheels and avionics add about 0.005 about z
  wheels:                                   # CubeSat-class wheels: 1 mN m, 5 mN m s each
    x: {axis_B: [1, 0, 0], max_torque_N_m: 0.001, max_momentum_N_m_s: 0.005}
    y: {axis_B: [0, 1, 0], max_torque_N_m: 0.001, max_momentum_N_m_s: 0.005}
    z: {axis_B: [0, 0, 1], max_torque_N_m: 0.001, max_momentum_N_m_s: 0.005}
initial:
  q_BN: [0, 0, 0, 1]
  omega_BN_B_rad_s: [0.05, -0.04, 0.03]     # 4 deg/s tip-off tumble: |H| = 2.6e-3 N m s
  wheel_momenta_N_m_s: [0, 0, 0]
dynamics:
  tick_s: 0.01
  lockstep: true
  real_time_factor: 0
  stale_command_timeout_s: 0.5
  status_period_s: 1
  lockstep_timeout_s: 10
  state_publish_every_ticks: 10
sensors:
  vectors:
    sun: {sensor_id: 1, r_N: [1, 0, 0], sigma: 0.002, period_s: 1}   # fine sun sensor, ~0.1 deg
    mag: {sensor_id: 2, r_N: [0.5, 0.8660254037844386, 0], sigma: 0.01, period_s: 1}   # ~0.6 deg, 60 deg from the sun
  gyro: {enabled: true, period_s: 0.1, sigma_v_rad_s: 1.0e-4, sigma_u_rad_s2: 1.0e-6}
estimator:
  filter: vi-s                              # unused with the gyro: the estimator is gyro-driven
  h_max_s: 0.1
  max_lag_s: 2
  sigma_omega0_rad_s: 0.05
  output_period_s: 0.1
  deadline_s: 1
controller:
  period_s: 0.1
  use_truth: false
  detumble_gain_N_m_s: 0.004                # I/K_d ≈ 10 s, as the demo's
  detumble_exit_rate_rad_s: 0.01
  target_q_RN: [0.2, -0.3, 0.4, 0.8426149773176358]
  pointing_k_N_m: 0.0012
  pointing_p_N_m_s: 0.008
  max_slew_rate_rad_s: 0.02                 # 8e-4 N m s of slew momentum, within the wheels' budget
  stale_estimate_timeout_s: 2
