# Seed 001 quarter car (Nkrumah et al., section 3.4; the vehicle of config/quarter_car_bump.yaml) on
# an ISO 8608 class C road at 20 m/s (72 km/h). A standard ROS 2 params file: suspension-sim and the node
# graph read the same file.
#
# Convention (docs/elements/roads.md): displacement PSD Gd(n) = Gd(n0) (n/n0)^-2,
# n0 = 0.1 cycles/m, class C geometric mean Gd(n0) = 256e-6 m^3, generated in space over
# 0.011-2.83 cycles/m (0.22-56.6 Hz at 20 m/s); RMS height over that band 15.2 mm. The seed picks the
# realisation: same seed, same road. Class, speed and seed are our choice (seed 001 gives no road).
#   suspension-sim config/iso8608_class_c.yaml -p road_generator:iso_class:=D -p road_generator:iso_seed:=7
/**:
  ros__parameters:
    time_step_s: 0.001        # s, 1 kHz loop
    duration_s: 20.0

/**/road_generator:
  ros__parameters:
    profile: iso8608
    start_time_s: 0.5         # s, flat before: the car starts at rest
    vehicle_speed_m_s: 20.0   # m/s
    iso_class: C
    iso_seed: 1
    iso_length_m: 1000.0      # m generated (50 s at 20 m/s); the road repeats after it
    iso_sample_spacing_m: 0.02   # m, spatial grid (Nyquist 25 cycles/m)
    iso_n_min_cycles_per_m: 0.011
    iso_n_max_cycles_per_m: 2.83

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
