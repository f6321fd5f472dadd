# Seed 002 (thesis "Improving Control Mechanism of an Active Air-Suspension System"): quarter car with
# an air spring driven by on/off solenoid valves and pressure-based control, over a speed hump with noise.
# A standard ROS 2 params file: suspension-sim and the node graph read the same file.
#   suspension-sim config/seed002_air_suspension.yaml                                  # pressure control
#   suspension-sim config/seed002_air_suspension.yaml -p controller:type:=passive      # valves shut
# Tuned (suspension-tune, docs/tuning.md): the law's gains below are not; the overlays
#   config/seed002_tuned_on_off.yaml, config/seed002_tuned_proportional.yaml are, read after this file:
#   suspension-sim config/seed002_air_suspension.yaml config/seed002_tuned_on_off.yaml
#
# The air spring is the pneumatic actuator: it carries the body (pneumatic_static_load_n = m_s g) and the
# plant's own spring is 0 (spring_stiffness_n_per_m: 0.0). The plant keeps the weak damper and friction.
/**:
  ros__parameters:
    time_step_s: 0.001        # s, 1 kHz loop
    duration_s: 6.0
    gravity_m_s2: 9.8         # seed 002 Table 3.1: -9.8 m/s^2 (z up here, so +9.8); shared by plant and controller

/**/road_generator:
  ros__parameters:
    # Seed 002 (section 3.1.3, Fig. 3.5-3.6) uses "a speed hump with a signal builder" plus noise and gives no
    # dimensions: the hump of config/speed_hump.yaml (TRRL round top, 3.7 m x 100 mm at 6 m/s) is our choice,
    # at 50 mm because the seed's rig has 0.6 - 0.436 m of sag and a small travel.
    profile: speed_hump
    start_time_s: 1.0         # s
    vehicle_speed_m_s: 6.0    # m/s
    hump_height_m: 0.05       # m (our choice, see above)
    hump_length_m: 3.7        # m
    hump_plateau_m: 0.0       # m
    hump_shape: circular
    noise_rms_m: 0.001        # m, our choice (seed 002 adds unspecified noise)
    noise_bandwidth_hz: 20.0  # Hz
    noise_seed: 2

/**/quarter_car_plant:
  ros__parameters:
    sprung_mass_kg: 240.0               # seed 002 Table 3.1: mass of body
    unsprung_mass_kg: 36.0              # seed 002 Table 3.1: mass of wheel
    tire_stiffness_n_per_m: 160000.0    # seed 002 Table 3.1: stiffness of tire
    spring_stiffness_n_per_m: 0.0       # the air spring (actuator) is the spring; Table 3.1's 16000 N/m is its
                                        # stiffness at stable height, matched by the gas model below
    damping_n_s_per_m: 1400.0           # seed 002 Table 3.1: "damping number" 1400 Ns/m
    friction_n: 6.0                     # seed 002 Table 3.1: friction 6 N (eq. 3.3 Fr), Coulomb, smoothed
    tire_damping_n_s_per_m: 0.0         # seed 002 eq. 3.11 has C_t but gives no value: 0
    tire_lift_off: true                 # seed 002 eq. 3.12
    bump_stop: true                     # keeps the gas volume positive if the travel runs out (our choice)
    bump_stop_compression_clearance_m: 0.12
    bump_stop_rebound_clearance_m: 0.12

/**/actuator:
  ros__parameters:
    type: pneumatic
    pneumatic_command_mode: force        # the controller demands a force; the actuator makes the valve orders
    pneumatic_valve_type: on_off         # seed 002 section 3.2.1: inlet/outlet pairs, force-rate thresholds
    pneumatic_force_model: polytropic    # stiffness_law: seed 002 eq. 3.13 instead (constant volume, K(P) d)
    pneumatic_area_type: constant
    pneumatic_area_m2: 0.0062            # Firestone datasheet B-2 (seed 002 appendix): 62 cm^2 at 220 mm; the
                                         # thesis never states the area it used
    pneumatic_volume_m3: 0.001547        # datasheet B-2: 1547 cm^3 at 220 mm (design height 215 mm)
    pneumatic_polytropic_index: 1.34     # our choice: n P0 A^2 / V0 = 16005 N/m, Table 3.1's 16000 N/m
                                         # (n = 1.4 would give 16.7 kN/m)
    pneumatic_static_load_n: 2352.0      # N, m_s g = 240 kg * 9.8 m/s^2 (P0 = 481 kPa absolute, 3.8 bar gauge)
    pneumatic_atmospheric_pressure_pa: 101325.0
    pneumatic_gas_constant_j_per_kg_k: 287.05   # dry air (seed 002 eq. 3.4 names R, gives no value)
    pneumatic_temperature_k: 293.15      # K, room temperature (our choice; the seed gives none)
    pneumatic_supply_pressure_pa: 901325.0       # 0.8 MPa gauge: the valve's highest working pressure (datasheet B-4)
    pneumatic_valve_area_m2: 12.0e-6     # datasheet B-4, 4V230C-08 (3-position): effective sectional area 12 mm^2
    pneumatic_discharge_coefficient: 1.0 # the datasheet area is already effective
    pneumatic_solenoid_delay_s: 0.05     # seed 002 section 3.2.4: "50ms delay to open the throttle"
    pneumatic_on_off_low_rate_n_per_s: 10.0    # seed 002 3.2.1: "above and below 10 N/s" (the next sentence says 100)
    pneumatic_on_off_high_rate_n_per_s: 200.0  # seed 002 3.2.1: "above or below 200 N/s"
    pneumatic_on_off_min_pulse_s: 0.05   # datasheet B-4: shortest excitation time 0.05 s (seed 002 eq. 3.16 rule)
    pneumatic_stiffness_a_n_per_m: 0.0   # seed 002 eq. 3.9 K = 0 + 0.6 P - 0.5 P^2 (used by stiffness_law only);
    pneumatic_stiffness_b_n_per_m_pa: 0.06     # "kN/mm" with P in MPa gives 157 kN/m at 0.39 MPa, ten times
    pneumatic_stiffness_c_n_per_m_pa2: 5.0e-8  # Table 3.1's 16 kN/m; read as kN/cm it gives 15.8 kN/m: we take that
    pneumatic_substeps: 10

/**/controller:
  ros__parameters:
    type: pressure_control               # passive: the controller demands 0 N, the valves then only level the spring
    pressure_control_damping_n_s_per_m: 1400.0   # cancels the plant damper (seed 002 eq. 3.14, body held still)
    pressure_control_stiffness_n_per_m: 8000.0   # our choice: keep half the air spring rate (0 would let the body drift)
    pressure_control_skyhook_n_s_per_m: 2000.0   # our choice: damping of the body (the seed's law has none left)

/**/bag_recorder:
  ros__parameters:
    # the loop topics plus the air-spring pressure (sensor_msgs/FluidPressure, absolute Pa)
    topics: [road/profile, plant/state, plant/body_imu, controller/command, actuator/state, actuator/pressure/air]
