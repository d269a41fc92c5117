# A lockstep fault campaign (qvsim run scenarios/faults_lockstep.yaml --dds fastdds|cyclone|MIXED):
# the faults.yaml spacecraft with lockstep on, three kills each of the estimator and the controller,
# two each of the dynamics and the sensors, and a pause. Every service waits at the lockstep
# barrier while another is down, so the loop stands still during an outage and goes on where it
# stopped. Schema: scenarios/README.md, "Simulation scenarios"; faults: docs/services.md.
seed: 42
duration_s: 280
spacecraft:
  inertia_kg_m2: [10, 12, 8]
  wheels:
    x: {axis_B: [1, 0, 0], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
    y: {axis_B: [0, 1, 0], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
    z: {axis_B: [0, 0, 1], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
initial:
  q_BN: [0, 0, 0, 1]
  omega_BN_B_rad_s: [0.05, -0.04, 0.03]
  wheel_momenta_N_m_s: [0, 0, 0]
dynamics:
  tick_s: 0.01
  lockstep: true                  # every service waits for the others: a campaign is repeatable
  real_time_factor: 0
  stale_command_timeout_s: 0.5
  status_period_s: 1
  lockstep_timeout_s: 20           # > 2 × the longest outage (kills: restart_after_s + allowance)
  checkpoint_every_ticks: 100     # a restarted dynamics resumes from at most 1 s of sim time back
sensors:
  vectors:
    sun: {sensor_id: 1, r_N: [1, 0, 0], sigma: 0.001, period_s: 1}
    mag: {sensor_id: 2, r_N: [0.5, 0.8660254037844386, 0], sigma: 0.003, period_s: 1}
  gyro: {enabled: false, period_s: 0.1, sigma_v_rad_s: 1.0e-4, sigma_u_rad_s2: 1.0e-6}
estimator:
  filter: vi-s
  process_noise_q_w: 1.0e-6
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
supervision:
  restart: on_failure             # an unplanned exit is restarted after 0.5, 1, 2 ... s
  max_restarts: 3
  backoff_s: 0.5
  backoff_max_s: 8
faults:  # at_s: sim time; kill and pause durations: wall clock
  estimator_crash_1:  {type: kill, target: estimator, at_s: 30, restart_after_s: 1}
  controller_crash_1: {type: kill, target: controller, at_s: 50, restart_after_s: 1}
  dynamics_crash_1:   {type: kill, target: dynamics, at_s: 70, restart_after_s: 1}
  sensors_crash_1:    {type: kill, target: sensors, at_s: 90, restart_after_s: 1}
  estimator_crash_2:  {type: kill, target: estimator, at_s: 110, restart_after_s: 1}
  controller_crash_2: {type: kill, target: controller, at_s: 130, restart_after_s: 1}
  sensors_stall:      {type: pause, target: sensors, at_s: 150, duration_s: 2}
  dynamics_crash_2:   {type: kill, target: dynamics, at_s: 170, restart_after_s: 1}
  sensors_crash_2:    {type: kill, target: sensors, at_s: 190, restart_after_s: 1}
  estimator_crash_3:  {type: kill, target: estimator, at_s: 210, restart_after_s: 1}
  controller_crash_3: {type: kill, target: controller, at_s: 230, restart_after_s: 1}
