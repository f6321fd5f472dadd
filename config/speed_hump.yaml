# Seed 001 quarter car (the vehicle of config/quarter_car_bump.yaml) over a round-top road hump.
# A standard ROS 2 params file: suspension-sim and the node graph read the same file.
#
# The hump is the classic TRRL round-top (Watts) profile: a circular arc 3.7 m long and 100 mm high
# (hump_plateau_m 0; with a plateau it becomes a flat-topped hump whose ramps are circular arcs).
# Seed 002 drives its quarter car over a speed hump with noise but gives no dimensions; shape, size,
# speed (6 m/s, 21.6 km/h) and the 1 mm noise below are our choice.
#   suspension-sim config/speed_hump.yaml -p road_generator:hump_shape:=sinusoidal -p road_generator:hump_plateau_m:=2.0
/**:
  ros__parameters:
    time_step_s: 0.001        # s, 1 kHz loop
    duration_s: 5.0

/**/road_generator:
  ros__parameters:
    profile: speed_hump
    start_time_s: 1.0         # s, the wheel reaches the hump
    vehicle_speed_m_s: 6.0    # m/s
    hump_height_m: 0.1        # m
    hump_length_m: 3.7        # m, total length along the road
    hump_plateau_m: 0.0       # m, flat top (0: one circular arc)
    hump_shape: circular      # circular | sinusoidal | linear
    noise_rms_m: 0.001        # m, band-limited white height noise (0: off), as seed 002 adds noise to its hump
    noise_bandwidth_hz: 20.0  # Hz
    noise_seed: 1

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
