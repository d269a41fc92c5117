# The seed's §9A / vi_spec §10.3: free rigid body, I = diag(1, 2, 3), ω0 = [π/4, −π/5, π/6] rad/s,
# h = 0.2 s, 1e6 steps (2e5 s). Run:  build/bin/qvsim propagate --scenario scenarios/paper_free_body.yaml --out fb.csv
# (any flag overrides the file, e.g. --integrator rk4 or --duration 20000).
spacecraft:
  inertia_kg_m2: [1, 2, 3]
initial:
  q_BN: [0, 0, 0, 1]
  omega_BN_B_rad_s: [0.7853981633974483, -0.6283185307179586, 0.5235987755982988]  # [π/4, −π/5, π/6]
integrator:
  method: vi
  dt_s: 0.2
  duration_s: 200000
  every: 100
