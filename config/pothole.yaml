# Seed 001 quarter car (the vehicle of config/quarter_car_bump.yaml) through a pothole at 10 m/s.
# A standard ROS 2 params file: suspension-sim and the node graph read the same file.
#
# The pothole is a trapezoidal pit: 60 cm long at the surface, 5 cm deep, edges with a 5 cm horizontal
# run (pothole_edge_m 0.0 gives vertical edges). The wheel is a point contact: a real tyre would bridge
# part of it. Size and speed are our choice (the seeds have no pothole). The passive wheel cannot follow
# the 5 cm drop in 5 mm of travel at this speed: the tire leaves the road for a moment (min tire load 0).
/**:
  ros__parameters:
    time_step_s: 0.001        # s, 1 kHz loop
    duration_s: 3.0

/**/road_generator:
  ros__parameters:
    profile: pothole
    start_time_s: 1.0         # s, the wheel reaches the pothole
    vehicle_speed_m_s: 10.0   # m/s
    pothole_depth_m: 0.05     # m
    pothole_length_m: 0.6     # m at the surface
    pothole_edge_m: 0.05      # m, run of each edge (0: vertical)
    pothole_edge_shape: linear   # linear | sinusoidal | circular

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
