# The seed's §9B / vi_spec §10.4: Kane damper I_D = 0.2 on I = diag(1, 2, 3), co-rotating start
# (ω_D0 = ω0: omega0_rad_s is left out), h = 0.3 s, T = 300 s. The paper sweeps C over
# 0.1, 1, 10, 100 (`qvsim paper` does); this file holds C = 1.
spacecraft:
  inertia_kg_m2: [1, 2, 3]
  damper:
    inertia_kg_m2: 0.2
    damping_N_m_s: 1.0
initial:
  omega_BN_B_rad_s: [0.7853981633974483, -0.6283185307179586, 0.5235987755982988]  # [π/4, −π/5, π/6]
integrator:
  method: vi
  dt_s: 0.3
  duration_s: 300
