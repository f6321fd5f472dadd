# A seed 002 flavoured corner with every nonlinear plant element switched on: gas (air) spring,
# asymmetric damper, progressive bump stops, Coulomb friction. Seed 002 is the thesis "Improving
# Control Mechanism of an Active Air-Suspension System"; its Table 3.1 gives the corner:
# 240 kg body, 36 kg wheel, tire 160000 N/m, air spring 16000 N/m "in stable height", damping
# 1400 N*s/m, friction 6 N, gravity 9.8 m/s^2. What the seed does not give is ours (marked below).
#
#   suspension-sim config/nonlinear_elements.yaml
#   suspension-sim config/nonlinear_elements.yaml -p quarter_car_plant:bump_stop:=false
/**:
  ros__parameters:
    time_step_s: 0.001
    duration_s: 5.0
    gravity_m_s2: 9.8                   # seed 002 Table 3.1 (plant and controller must agree: set here)

/**/road_generator:
  ros__parameters:
    # Seed 002 drives over a speed hump (its Fig. 3.5) without giving its size; ours: 10 cm high,
    # 3 m long at 5 m/s (18 km/h). Passive, the suspension reaches both stops (about 0.13 s on the
    # compression stop, 0.05 s on the rebound stop) and the tire stays on the road.
    profile: cosine_bump
    start_time_s: 0.5
    bump_height_m: 0.1
    bump_length_m: 3.0
    vehicle_speed_m_s: 5.0

/**/quarter_car_plant:
  ros__parameters:
    sprung_mass_kg: 240.0               # seed 002 Table 3.1
    unsprung_mass_kg: 36.0              # seed 002 Table 3.1
    tire_stiffness_n_per_m: 160000.0    # seed 002 Table 3.1
    tire_damping_n_s_per_m: 0.0         # seed 002 eq. 3.11 has a tire damping term but no value
    tire_lift_off: true                 # seed 002 eq. 3.12
    # Gas spring F = (P - P_atm) A, P = P0 (V0 / V)^n (seed 002 eq. 3.15 with the polytropic law).
    # P0 is computed from the load: P0 = P_atm + m_s g / A = 101325 + 240 * 9.8 / 0.01 = 336525 Pa.
    # Area ours (0.01 m^2, ~11 cm diameter); V0 chosen so that the small-signal stiffness
    # n P0 A^2 / V0 = 1.4 * 336525 * 1e-4 / 2.9446e-3 = 16000 N/m, seed 002 Table 3.1.
    spring_type: gas
    gas_spring_area_m2: 0.01
    gas_spring_volume_m3: 2.9446e-3
    gas_spring_polytropic_index: 1.4    # adiabatic air (the dynamic stiffness of an air spring)
    atmospheric_pressure_pa: 101325.0
    spring_stiffness_n_per_m: 16000.0   # not used by the gas spring; the same small-signal rate, for reference
    # Asymmetric damper: seed 002 gives one coefficient, 1400 N*s/m; split 3:1 rebound:compression
    # (ours) with the same mean, so the linearised damper is still 1400 N*s/m.
    damper_type: bilinear
    damper_rebound_n_s_per_m: 2100.0
    damper_compression_n_s_per_m: 700.0
    damping_n_s_per_m: 1400.0           # not used by the bilinear damper; seed 002 value, for reference
    # Bump stops (seed 002 gives no travel limits; ours): 4.5 cm free compression, 6 cm free rebound,
    # F = k_1 x + k_3 x^3 with 20 kN/m and 2e9 N/m^3 (2.2 kN at 1 cm, 20 kN at 2 cm), light damping.
    bump_stop: true
    bump_stop_compression_clearance_m: 0.045
    bump_stop_rebound_clearance_m: 0.06
    bump_stop_stiffness_n_per_m: 20000.0
    bump_stop_cubic_stiffness_n_per_m3: 2.0e9
    bump_stop_damping_n_s_per_m: 500.0
    bump_stop_damping_depth_m: 0.005
    # Coulomb friction: 6 N, seed 002 Table 3.1; smoothed over 0.01 m/s (see the plant element docs).
    friction_n: 6.0
    friction_velocity_scale_m_s: 0.01

/**/actuator:
  ros__parameters:
    type: ideal
    time_constant_s: 0.005
    max_force_n: 3000.0

/**/controller:
  ros__parameters:
    type: passive
