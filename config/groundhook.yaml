# Groundhook on the seed 001 quarter car (Nkrumah et al., section 3.4: 300 kg / 80 kg / 17200 N/m /
# 196000 N/m / 1200 N*s/m), driven at its wheel-hop resonance: what groundhook is for.
#
# Groundhook is a damper between the wheel and the ground: F_a = +c_gnd * v_u (F_a > 0 pushes body and
# wheel apart, so the wheel feels -c_gnd * v_u). It damps the wheel-hop mode (road holding) and pushes
# the reaction into the body. The road (ours, not from a seed) is a 5 mm sine at 8.2 Hz, the wheel-hop
# natural frequency of the linear model (sqrt((k_s + k_t) / m_u) / 2 pi = 8.2 Hz).
#
#   suspension-sim config/groundhook.yaml                              # groundhook
#   suspension-sim config/groundhook.yaml -p controller:type:=passive  # baseline
# Offline, 5 s: RMS dynamic tire load about 1090 N with groundhook vs 2100 N passive, and the minimum
# tire load rises from about 520 N to about 2090 N; RMS body acceleration about the same (2.20 vs 2.19 m/s^2).
# On a long, low-frequency bump (config/quarter_car_bump.yaml) groundhook makes the body and even the
# tire load worse than passive: the reaction force excites the body mode.
/**:
  ros__parameters:
    time_step_s: 0.001        # s, 1 kHz loop
    duration_s: 5.0           # s

/**/road_generator:
  ros__parameters:
    profile: sine
    start_time_s: 0.5         # s
    sine_amplitude_m: 0.005   # m
    sine_frequency_hz: 8.2    # Hz, wheel-hop resonance of the seed 001 car

/**/quarter_car_plant:
  ros__parameters:
    sprung_mass_kg: 300.0               # seed 001: M_s
    unsprung_mass_kg: 80.0              # seed 001: M_u
    spring_stiffness_n_per_m: 17200.0   # seed 001: K_s
    damping_n_s_per_m: 1200.0           # seed 001: C_s (the passive damper stays; groundhook adds to it)
    tire_stiffness_n_per_m: 196000.0    # seed 001: K_t
    tire_damping_n_s_per_m: 0.0
    tire_lift_off: true

/**/actuator:
  ros__parameters:
    type: ideal
    time_constant_s: 0.005    # s (our choice)
    max_force_n: 3000.0       # N
    max_force_rate_n_per_s: 1.0e6

/**/controller:
  ros__parameters:
    type: groundhook
    groundhook_gain_n_s_per_m: 1500.0   # N*s/m, about 0.18 of the wheel-hop critical damping 2 sqrt((k_s + k_t) m_u)
