# Seed 003 ("Research on Truck Active Suspension Systems Effectiveness with Auxiliary Hydraulic
# Cylinders"): the truck quarter car with an auxiliary double-acting hydraulic cylinder and servo valve
# (seed 003 eq. 1-6), PID on body minus road (section 2), over the 17.5 cm step (section 4, Fig. 10).
#
#   suspension-sim config/seed003_hydraulic_truck.yaml
#   suspension-sim config/seed003_hydraulic_truck.yaml -p actuator:type:=ideal -p controller:type:=passive   # passive, F_a = 0
#
# Passive in the seed means F_a = 0 (section 2): no cylinder. Compare with the ideal actuator and the
# passive controller, not with the cylinder at a null command (a shut valve locks the oil column).
#
# Offline, 5 s (step at 0.5 s), ours vs seed 003:
#   first body peak     231.5 mm (PID + cylinder) vs 269.1 mm passive: -14.0 %  (Table 1: 219.1 vs 263.1, -16.7 %)
#                       237.3 mm with the cylinder's valve shut (controller passive): most of the gain is the
#                       piston bypass below, the PID adds -2.4 %
#   time to stay within 5 % of the step: 1.42 s vs 2.85 s passive     (seed: damping time 0.92 s vs 1.61 s)
#   peak body acceleration 13.8 vs 9.7 m/s^2 passive: WORSE             (Table 2: -45.2 %), the oil column
#                       transmits the step's stroke rate to the body.
# Not a reproduction: the bulk modulus, valve size, spool lag and bypass are ours (the seed gives none).
# Tuned for the peak body acceleration (suspension-tune, docs/tuning.md): config/seed003_tuned_pid.yaml,
# read after this file; the best gains are 0 (the valve shut), 13.7 m/s^2: the PID cannot lower the peak.
/**:
  ros__parameters:
    time_step_s: 0.001        # s
    duration_s: 5.0           # s

/**/road_generator:
  ros__parameters:
    profile: step
    start_time_s: 0.5         # s
    step_height_m: 0.175      # m, seed 003 section 3-4: 17.5 cm step
    step_rise_time_s: 0.05    # s, ours (the seed does not give the crossing speed); as config/tabulated_damper.yaml

/**/quarter_car_plant:
  ros__parameters:
    sprung_mass_kg: 1300.0              # seed 003 (below eq. 1): m
    unsprung_mass_kg: 200.0             # seed 003: m_1
    # Seed 003 prints C = 220000 N/m (spring) and C_L = 29000 N/m (tire). As printed the truck would
    # sit 51 cm deep in its tire; swapped, the passive body damping ratio 3500 / (2 sqrt(29000 * 1300))
    # = 0.285 is near the seed's 0.260. Swapped, as config/pid_seed003_like.yaml and
    # config/tabulated_damper.yaml.
    spring_stiffness_n_per_m: 29000.0
    tire_stiffness_n_per_m: 220000.0
    damping_n_s_per_m: 3500.0           # seed 003: K (printed "Ns/m^2", a unit typo: N*s/m); linear, not Fig. 6-7
    tire_damping_n_s_per_m: 3500.0      # seed 003: K_L (same unit typo)
    tire_lift_off: true

/**/actuator:
  ros__parameters:
    type: hydraulic
    max_force_n: 20000.0                # N, force-mode demand limit (not used in valve mode)
    # Chamber B extends the cylinder (F_a > 0 lifts the body in seed 003 eq. 1, and F_a = P_B S_B - P_A S_A,
    # eq. 6); eq. 2 (chamber A pressure rises as the suspension extends) agrees. The seed's words
    # "S_A, S_B: area without and with the piston rod" would make the rod side extend, which a plain
    # cylinder cannot do; it gives one area only (S_a = 0.01 m^2), so we take a through-rod cylinder,
    # S_A = S_B = 0.01 m^2. Eq. 3 prints chamber B's piston term with chamber A's sign; we use the sign
    # volume balance requires (see docs/elements/hydraulic.md).
    hydraulic_area_a_m2: 0.01           # m^2, seed 003: S_a
    hydraulic_area_b_m2: 0.01           # m^2, ours (through-rod), see above
    hydraulic_volume_a_m3: 0.002        # m^3, seed 003: V_A
    hydraulic_volume_b_m3: 0.002        # m^3, seed 003: V_B
    # Bulk modulus K_e: named in eq. 2-3 but no value given. 1.0e9 Pa is ours: an effective value for
    # mineral oil (1.4-1.8e9 Pa) with hoses and some entrained air.
    hydraulic_bulk_modulus_pa: 1.0e9
    # P_v = 10342500 Pa (1500 psi) in seed 003; read as gauge, absolute = 10342500 + 101325.
    hydraulic_supply_pressure_pa: 10443825.0
    hydraulic_return_pressure_pa: 101325.0   # Pa, ours: tank at atmosphere
    # "The initial pressure in chambers A and B is considered to be zero" (seed 003, before eq. 2):
    # gauge zero at both chambers would leave no force authority in the retracting direction of a
    # critically centred valve; we start both at mid pressure (zero net force, like the seed).
    hydraulic_initial_pressure_fraction: 0.5
    hydraulic_relief_pressure_pa: 2.0e7      # Pa, ours
    hydraulic_min_pressure_pa: 0.0           # Pa, ours (cavitation floor)
    # Valve: seed 003 eq. 4 with rho = 9000000 "kg/m^3" as printed is 10^4 too dense for oil (850-900);
    # we take 870 kg/m^3. k_t (eq. 4) and Q_dn, dP_dn (eq. 5) are not given: C_d A_max = 1e-5 m^2
    # is ours (about 60 L/min per edge at 5 MPa drop).
    hydraulic_valve_flow_model: orifice
    hydraulic_oil_density_kg_m3: 870.0
    hydraulic_valve_discharge_area_m2: 1.0e-5
    hydraulic_spool_max_opening_m: 0.001     # m, seed 003: X_dn = 1 mm
    hydraulic_spool_time_constant_s: 0.01    # s, ours (servo-valve spool, not given)
    # Seed 003 neglects leakage. Without it, a shut or slow valve locks the oil column: the step drives
    # the stroke at up to 3.5 m/s (a flow S v = 0.035 m^3/s, 2100 L/min), the cylinder transmits the step
    # to the body (first body peak 344 mm, 38 kN in the cylinder, vs 269 mm without cylinder). We add a
    # piston bypass C_i = 3e-8 m^3/(s*Pa): with the valve shut and equal areas it is a damper
    # c = S^2 / C_i = 3333 N*s/m in series with the oil column (stiffness 2 beta S^2 / V = 1e8 N/m).
    # Ours, not the seed's; it roughly doubles the damping that seed 003's K = 3500 N*s/m gives.
    hydraulic_internal_leakage_m3_per_s_pa: 3.0e-8
    hydraulic_external_leakage_m3_per_s_pa: 0.0
    # Seed 003's PID drives the valve displacement directly: the demand is the spool displacement, m.
    hydraulic_command_mode: valve

/**/controller:
  ros__parameters:
    type: pid
    pid_feedback: body_minus_road       # e = z_s - z_r (seed 003 section 2)
    # Seed 003 gains k_P = 0.002, k_D = 0.002, k_I = 0.026 (section 2), read as metres of spool per
    # metre of error (per m*s, per m/s): the output is the spool displacement X (m). The package's PID
    # names its gains in N because it usually demands a force; in valve mode read N as m of spool.
    pid_kp_n_per_m: 0.002
    pid_ki_n_per_m_s: 0.026
    pid_kd_n_s_per_m: 0.002
    pid_output_limit_n: 0.001           # m of spool: X_dn, full opening
    pid_derivative_filter_time_constant_s: 0.0
