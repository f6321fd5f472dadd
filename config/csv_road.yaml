# The seed 001 quarter car (as in quarter_car_bump.yaml) driven over a road read from a CSV file of
# distance (m) and height (m): config/roads/example_profile.csv (40 m, made up for the docs and
# tests). csv_path is resolved against the working directory: run from the repository root, or
# give an absolute path.
/**:
  ros__parameters:
    time_step_s: 0.001
    duration_s: 2.5

/**/road_generator:
  ros__parameters:
    profile: csv
    csv_path: config/roads/example_profile.csv
    vehicle_speed_m_s: 16.0     # m/s: 40 m in 2.5 s
    start_time_s: 0.0

/**/quarter_car_plant:
  ros__parameters:
    sprung_mass_kg: 300.0               # seed 001
    unsprung_mass_kg: 80.0              # seed 001
    spring_stiffness_n_per_m: 17200.0   # seed 001
    damping_n_s_per_m: 1200.0           # seed 001
    tire_stiffness_n_per_m: 196000.0    # seed 001

/**/controller:
  ros__parameters:
    type: passive
