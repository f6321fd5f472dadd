# Semi-active suspension: the seed 001 quarter car with a variable damper instead of its passive one,
# driven by clipped continuous skyhook, over the bump of config/quarter_car_bump.yaml.
#
# The damper (actuator type semi_active) gives F = -c (v_s - v_u) with c_min <= c <= c_max and a
# first-order lag on c; it can only dissipate (F (v_s - v_u) <= 0). The controller demands a force, the
# damper sets the nearest coefficient it can: c_target = clip(-F / (v_s - v_u), c_min, c_max); a demand
# that would need energy gives c_min.
#   skyhook_clipped: F = -c_sky v_s where v_s (v_s - v_u) > 0, else 0 (c_min)
#   skyhook_on_off:  c_max where v_s (v_s - v_u) > 0, else c_min, demanded as F = -c (v_s - v_u) with
#                    on_off_high_damping_n_s_per_m >= c_max and on_off_low_damping_n_s_per_m <= c_min
#   suspension-sim config/semi_active_skyhook.yaml -p controller:type:=skyhook_on_off
#
# The plant's own passive damper is set to 0 here: the variable damper does the work (a small base
# value would model a damper with a fixed bleed in parallel). Baseline: config/quarter_car_bump.yaml,
# passive (1200 N*s/m). Offline, 5 s: RMS body acceleration 0.72 m/s^2 (clipped) and 0.97 (on-off)
# vs 1.20 passive; RMS dynamic tire load 320 N and 456 N vs 384 N. c_min, c_max and the 10 ms valve lag
# are our choice (typical of a continuously variable damper for this corner; seed 001 gives no range).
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
    damping_n_s_per_m: 0.0              # N*s/m: no passive damper, the semi-active one replaces it
    tire_stiffness_n_per_m: 196000.0    # seed 001
    tire_damping_n_s_per_m: 0.0
    tire_lift_off: true

/**/actuator:
  ros__parameters:
    type: semi_active
    c_min_n_s_per_m: 300.0            # N*s/m, softest setting (a quarter of seed 001's 1200)
    c_max_n_s_per_m: 4000.0           # N*s/m, hardest setting
    damping_time_constant_s: 0.01     # s, valve response (our choice)
    command_mode: force               # the laws demand forces

/**/controller:
  ros__parameters:
    type: skyhook_clipped             # or skyhook_on_off
    skyhook_gain_n_s_per_m: 3000.0    # N*s/m, c_sky
    on_off_high_damping_n_s_per_m: 4000.0   # N*s/m, = c_max: on-off switches to c_max
    on_off_low_damping_n_s_per_m: 0.0       # N*s/m, <= c_min: on-off switches to c_min
