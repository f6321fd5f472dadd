# Hybrid skyhook/groundhook on the seed 001 quarter car over the bump of config/quarter_car_bump.yaml.
#
#   F_a = c_hyb * (alpha * (-v_s) + (1 - alpha) * v_u)       (N; v_s, v_u absolute velocities, m/s)
#
# alpha = 1 is skyhook (body to sky), alpha = 0 groundhook (wheel to ground); c_hyb is the total gain.
# Trade-off on this bump (offline, 5 s; passive: RMS body acceleration 1.20 m/s^2, RMS dynamic tire
# load 384 N):
#   alpha 1.0: 0.70 m/s^2, 324 N      alpha 0.9: 0.83 m/s^2, 359 N
#   alpha 0.8: 0.99 m/s^2, 398 N      alpha 0.5: 1.53 m/s^2, 540 N
# A long bump excites the body mode, where the groundhook share costs comfort and road holding; at the
# wheel-hop frequency it pays (config/groundhook.yaml). Sweep alpha without editing the file:
#   suspension-sim config/hybrid.yaml -p controller:hybrid_alpha:=0.5
# The bump (8 cm, 3 m at 8 m/s) is ours; seed 001 gives the vehicle, not the road.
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
    time_constant_s: 0.005    # s (our choice)
    max_force_n: 3000.0       # N
    max_force_rate_n_per_s: 1.0e6

/**/controller:
  ros__parameters:
    type: hybrid
    hybrid_gain_n_s_per_m: 3000.0   # N*s/m, total gain (the skyhook gain of config/quarter_car_bump.yaml)
    hybrid_alpha: 0.9               # -, mostly skyhook
