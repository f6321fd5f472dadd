# A measured-style damper characteristic (tabulated force over velocity, like seed 003 Fig. 6-7) on
# the seed 003 truck corner over its 17.5 cm step. Seed 003 is "Research on Truck Active Suspension
# Systems Effectiveness with Auxiliary Hydraulic Cylinders".
#
# Seed 003 measured its damper on a test stand over a small working area (Fig. 6) and extended the
# curve over the whole range "by interpolation based on the damping theory" (Fig. 7); the text gives
# the curves as figures only, no numbers. The table below is therefore ours: digressive, harder in
# rebound than in compression, with a low-speed mean slope of 3500 N*s/m, the damping coefficient
# K of seed 003 eq. (1). Beyond the table the force is extrapolated with the end slopes.
#
# Sign convention of the table (the package's, not the seed's): velocity = v_s - v_u, rebound
# (extension) positive; force = damping force with the sign of the velocity. Seed 003 plots over
# v_k = Z1' - Z' (compression positive) the force on the body, F_K(v_k): F_table(v) = -F_K(-v).
#
#   suspension-sim config/tabulated_damper.yaml
#   suspension-sim config/tabulated_damper.yaml -p quarter_car_plant:damper_type:=linear   # 3500 N*s/m
/**:
  ros__parameters:
    time_step_s: 0.001
    duration_s: 5.0

/**/road_generator:
  ros__parameters:
    profile: step
    start_time_s: 0.5
    step_height_m: 0.175      # m, seed 003 section 3 (17.5 cm step)
    step_rise_time_s: 0.05    # s, ours (the seed does not give the crossing speed)

/**/quarter_car_plant:
  ros__parameters:
    sprung_mass_kg: 1300.0              # seed 003: m
    unsprung_mass_kg: 200.0             # seed 003: m_1
    # Seed 003 lists C = 220000 N/m for the spring and C_L = 29000 N/m for the tire. Read as printed,
    # the truck would sit 51 cm deep in its tires (1500 kg * 9.81 / 29000 N/m). Swapped, the
    # passive body mode has zeta = K / (2 sqrt(C m)) = 3500 / (2 sqrt(29000 * 1300)) = 0.285, close
    # to the damping ratio 0.260 the seed reports for the passive system (section 4); unswapped it
    # would be 0.103. So: spring 29000, tire 220000.
    spring_stiffness_n_per_m: 29000.0
    tire_stiffness_n_per_m: 220000.0
    tire_damping_n_s_per_m: 3500.0      # seed 003: K_L (printed unit N*s/m^2 read as N*s/m)
    tire_lift_off: true
    damping_n_s_per_m: 3500.0           # seed 003: K; used when damper_type is linear
    damper_type: tabulated
    damper_table_velocity_m_s: [-1.5, -0.6, -0.3, -0.1, 0.0, 0.1, 0.3, 0.6, 1.5]
    damper_table_force_n: [-2050.0, -1150.0, -700.0, -250.0, 0.0, 450.0, 1250.0, 2000.0, 3350.0]
    # Slopes: compression 2500 N*s/m below 0.1 m/s, then 2250, 1500, 1000; rebound 4500, then 4000,
    # 2500, 1500. Mean at rest (2500 + 4500) / 2 = 3500 N*s/m: the linearised damper is seed 003's K.
    # The step drives the damper to about -3.5 m/s, beyond the table: there the end slope continues.

/**/actuator:
  ros__parameters:
    type: ideal
    time_constant_s: 0.005
    max_force_n: 20000.0

/**/controller:
  ros__parameters:
    type: passive
