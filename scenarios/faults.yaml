# The fault campaign (docs/services.md, "Faults"): the demo spacecraft in real time at 4× the wall
# clock, with one fault of each kind, each given time to recover before the next:
#   qvsim hosts up 3
#   qvsim run scenarios/faults.yaml --deployment deploy/examples/three-hosts.yaml
#   qvsim report out/run-<timestamp>      # the faults table: each fault, its detection and recovery
#   qvsim hosts down
# (or on loopback: qvsim run scenarios/faults.yaml — then the network faults, loss and partition,
# are skipped, each with a note in summary.json "faults", and the rest runs as above).
# summary.json "faults" lists each fault with its detection latency and recovery, or for the
# topic faults (delay, drop) what the shim did and what the receivers counted; the launcher and
# the services' shims publish every step as an Event. Schema: scenarios/README.md ("Simulation
# scenarios"); faults: libs/core/sim_scenario.hpp.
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
  lockstep: false                 # real time: nothing waits, so a fault shows as it would in flight
  real_time_factor: 4
  stale_command_timeout_s: 0.5
  status_period_s: 1
  lockstep_timeout_s: 10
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
faults:  # at_s: sim time; kill/pause/loss/partition durations: wall clock; delay/drop: sim time
  late_vectors:    {type: delay, target: sensors, topic: qvsim/measurement/vector, at_s: 20, duration_s: 10, delay_s: 0.2}
  estimator_crash: {type: kill, target: estimator, at_s: 40, restart_after_s: 2}
  lossy_vectors:   {type: drop, target: sensors, topic: qvsim/measurement/vector, at_s: 65, duration_s: 10, probability: 0.5}
  sensors_stall:   {type: pause, target: sensors, at_s: 90, duration_s: 5}
  lossy_link:      {type: loss, target: controller, peer: dynamics, at_s: 115, duration_s: 5, percent: 30}   # --deployment only
  dynamics_crash:  {type: kill, target: dynamics, at_s: 140, restart_after_s: 1}
  controller_crash: {type: kill, target: controller, at_s: 190}   # restarted by the policy
  controller_cut:  {type: partition, target: controller, at_s: 220, duration_s: 6}   # --deployment only: its host cut off
