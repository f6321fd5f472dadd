# LQR on the seed 001 quarter car (Nkrumah et al., section 3.4) over the bump of
# config/quarter_car_bump.yaml.
#
# Full state feedback u = -K x, x = [z_s - z_u, v_s, z_u - z_r, v_u], all from plant/state and
# road/profile. K minimises
#   J = integral( q_a a_s^2 + q_t (z_s - z_u)^2 + q_d (z_u - z_r)^2 + r F^2 ) dt
# on a linear design model (the model_* parameters below: the controller does not see the plant's, so
# they repeat the plant section), solved with scipy.linalg.solve_continuous_are including the cross
# term that the body-acceleration weight brings (a_s depends on F).
# Offline, 5 s: RMS body acceleration 0.46 m/s^2 vs 1.20 passive, RMS dynamic tire load 269 N vs 384 N,
# peak travel 66 mm vs 75 mm. Raise lqr_body_acceleration_weight for comfort (10.0: 0.18 m/s^2, at
# 74 mm travel), raise lqr_suspension_travel_weight to keep travel down. The weights are our choice.
/**:
  ros__parameters:
    time_step_s: 0.001        # s
    duration_s: 5.0           # s

/**/road_generator:
  ros__parameters:
    profile: cosine_bump
    start_time_s: 1.0         # s
    bump_height_m: 0.08       # m
    bump_length_m: 3.0        # m
    vehicle_speed_m_s: 8.0    # m/s

/**/quarter_car_plant:
  ros__parameters:
    sprung_mass_kg: 300.0               # seed 001
    unsprung_mass_kg: 80.0              # seed 001
    spring_stiffness_n_per_m: 17200.0   # seed 001
    damping_n_s_per_m: 1200.0           # seed 001
    tire_stiffness_n_per_m: 196000.0    # seed 001
    tire_damping_n_s_per_m: 0.0
    tire_lift_off: true

/**/actuator:
  ros__parameters:
    type: ideal
    time_constant_s: 0.005    # s (our choice; the design assumes none)
    max_force_n: 3000.0       # N
    max_force_rate_n_per_s: 1.0e6

/**/controller:
  ros__parameters:
    type: lqr
    lqr_body_acceleration_weight: 1.0     # s^4/m^2
    lqr_suspension_travel_weight: 1.0e3   # 1/m^2
    lqr_tire_deflection_weight: 1.0e4     # 1/m^2
    lqr_force_weight: 1.0e-8              # 1/N^2
    model_sprung_mass_kg: 300.0           # kg, = plant
    model_unsprung_mass_kg: 80.0          # kg, = plant
    model_spring_stiffness_n_per_m: 17200.0    # N/m, = plant
    model_damping_n_s_per_m: 1200.0            # N*s/m, = plant
    model_tire_stiffness_n_per_m: 196000.0     # N/m, = plant
    model_tire_damping_n_s_per_m: 0.0          # N*s/m, = plant
