# Seed 001 quarter car (the vehicle of config/quarter_car_bump.yaml) on a swept sine road: a
# linear sweep of 5 mm amplitude from 0.5 Hz to 20 Hz over 60 s, through the body (about 1.1 Hz) and
# wheel-hop (about 8.2 Hz) modes. A standard ROS 2 params file: suspension-sim and the node graph read
# the same file; the frequency-response tool reads the same sweep parameters.
#
# Phase phi = 2 pi (f0 tau + (f1 - f0) tau^2 / (2 T)), tau = t - start_time_s, so the instantaneous
# frequency really ends at f1; sweep_type exponential gives f = f0 (f1/f0)^(tau/T). After the sweep the
# road holds its last height. The 5 mm amplitude is seed 000's base excitation (Table 1); at 10 mm the
# passive tire of this car leaves the road near wheel hop, which would make the run nonlinear. The band is
# our choice.
#   suspension-sim config/swept_sine.yaml -p road_generator:sweep_type:=exponential
/**:
  ros__parameters:
    time_step_s: 0.001        # s, 1 kHz loop
    duration_s: 62.0

/**/road_generator:
  ros__parameters:
    profile: swept_sine
    start_time_s: 1.0         # s
    sine_amplitude_m: 0.005   # m, seed 000 Table 1: amplitude of base excitation 5e-3 m
    sweep_start_hz: 0.5       # Hz, f0
    sweep_end_hz: 20.0        # Hz, f1
    sweep_duration_s: 60.0    # s, T
    sweep_type: linear        # linear | exponential

/**/quarter_car_plant:
  ros__parameters:
    sprung_mass_kg: 300.0               # seed 001: body mass M_s
    unsprung_mass_kg: 80.0              # seed 001: "suspension mass" M_u (wheel assembly)
    spring_stiffness_n_per_m: 17200.0   # seed 001: K_s
    damping_n_s_per_m: 1200.0           # seed 001: C_s
    tire_stiffness_n_per_m: 196000.0    # seed 001: K_u = K_t
    tire_damping_n_s_per_m: 0.0         # seed 001 neglects tire damping
    gravity_m_s2: 9.80665
    tire_lift_off: true

/**/actuator:
  ros__parameters:
    type: ideal
    time_constant_s: 0.005    # s, first-order lag of the force actuator (our choice; seed 001 assumes an ideal one)
    max_force_n: 3000.0       # N
    max_force_rate_n_per_s: 1.0e6

/**/controller:
  ros__parameters:
    type: passive             # passive | skyhook
    skyhook_gain_n_s_per_m: 3000.0   # N*s/m, about 0.66 of the body mode's critical damping 2*sqrt(k_s*m_s)
