# vi_spec §10.2: gyrostat with time-varying rotor momentum and a sinusoidal external torque,
#   ρ(t) = [0.1, −0.2, 0.3] + [0.2, 0.1, −0.15] sin(0.5 t)          (N m s, body axes)
#   τ(t) = 0.1 [cos 0.5t, sin 0.3t, −cos 0.7t]                       (N m, body axes)
# written as sines: cos x = sin(x + π/2), −cos x = sin(x − π/2). T = 50 s.
spacecraft:
  inertia_kg_m2: [1, 2, 3]
  rotors:
    momentum_N_m_s:
      offset: [0.1, -0.2, 0.3]
      amplitude: [0.2, 0.1, -0.15]
      frequency_rad_s: [0.5, 0.5, 0.5]
      phase_rad: [0, 0, 0]
  torque_ext_N_m:
    amplitude: [0.1, 0.1, 0.1]
    frequency_rad_s: [0.5, 0.3, 0.7]
    phase_rad: [1.5707963267948966, 0, -1.5707963267948966]
initial:
  omega_BN_B_rad_s: [0.7853981633974483, -0.6283185307179586, 0.5235987755982988]  # [π/4, −π/5, π/6]
integrator:
  method: vi
  dt_s: 0.05
  duration_s: 50
