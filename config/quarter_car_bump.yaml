# Quarter car of seed 001 (Nkrumah et al., "Review of Suspension Control ...", section 3.4) over a
# cosine bump. A standard ROS 2 params file: the offline simulator (suspension-sim) and the node
# graph read the same file.
#
# Passive or skyhook: set controller.type below, or override it without editing the file:
#   suspension-sim config/quarter_car_bump.yaml -p controller:type:=skyhook
#   ros2 run suspension_ros controller --ros-args --params-file config/quarter_car_bump.yaml --params-file config/skyhook.yaml
#   suspension-launch launch/quarter_car.launch.yaml controller:=skyhook
#
# Seed 001 gives the vehicle, not the road: its figures show motion starting at about 1.3 s. The bump
# here (8 cm high, 3 m long at 8 m/s, i.e. a speed hump crossed at 29 km/h) is our choice; it keeps the
# tire on the road with the passive suspension (minimum tire load about half the static load).
/**:
  ros__parameters:
    time_step_s: 0.001        # s, 1 kHz loop
    duration_s: 5.0           # s

/**/road_generator:
  ros__parameters:
    profile: cosine_bump
    start_time_s: 1.0         # s, the wheel reaches the bump
    bump_height_m: 0.08       # m
    bump_length_m: 3.0        # m along the road
    vehicle_speed_m_s: 8.0    # m/s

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
