# Seed 000 (Razdan, Bhave, Awasare 2014, "Comparison of Quarter Car Model of Active Pneumatic Suspensions
# using Mass Flow Control for a Small Car"): an air spring carries the body; the controller drives the
# air mass in and out. Its equations are lost in the text (only their numbers survive), so the model is
# rebuilt from the physics it states: ideal gas, adiabatic (n = 1.4), constant area, base excitation,
# mass flow proportional to the velocity difference base - body (section 2.2.1) or sinusoidal with a
# phase lag (section 2.2.2). See docs/elements/pneumatic.md.
#   suspension-sim config/seed000_mass_flow.yaml                                         # mass_flow_velocity
#   suspension-sim config/seed000_mass_flow.yaml -p controller:type:=passive             # air mass fixed
#   suspension-sim config/seed000_mass_flow.yaml -p controller:type:=mass_flow_sinusoidal
#   suspension-sim config/seed000_mass_flow.yaml -p road_generator:sine_frequency_hz:=3.0 -p controller:mass_flow_frequency_hz:=3.0
/**:
  ros__parameters:
    time_step_s: 0.001        # s, 1 kHz loop
    duration_s: 10.0

/**/road_generator:
  ros__parameters:
    profile: sine             # seed 000 eq. 11: base y = Y sin(w t); transmissibility over 0-10 Hz is a sweep of these
    sine_amplitude_m: 0.005   # seed 000 Table 1: amplitude of base excitation 5e-3 m
    sine_frequency_hz: 1.75   # Hz, our choice: about the passive natural frequency of this air spring (below)
    sine_ramp_cycles: 2.0     # fade-in, so that the start transient is small (our choice)
    start_time_s: 0.0

/**/quarter_car_plant:
  ros__parameters:
    sprung_mass_kg: 178.0               # seed 000 Table 1: sprung mass
    # Seed 000 is a one-mass model on an excited base ("unsprung mass assumed to have infinite stiffness").
    # Our plant has a wheel: a light wheel on a stiff tire puts the wheel mode at 50 Hz, far above the
    # 0-10 Hz of the seed, so the wheel follows the road as the seed's base does (our choice).
    unsprung_mass_kg: 25.0
    tire_stiffness_n_per_m: 2500000.0
    spring_stiffness_n_per_m: 0.0       # the air spring (actuator) is the spring
    # Seed 000 names no damper, but a passive air spring without one has infinite transmissibility at
    # resonance; 300 N*s/m (damping ratio 0.077 with the 21.6 kN/m air spring) is our choice.
    damping_n_s_per_m: 300.0
    gravity_m_s2: 9.80665
    tire_lift_off: true

/**/actuator:
  ros__parameters:
    type: pneumatic
    pneumatic_command_mode: mass_flow    # the controller's command is a mass flow in kg/s (seed 000's laws)
    pneumatic_max_mass_flow_kg_s: 0.05   # kg/s, far above what the laws ask here (about 1e-3 kg/s)
    pneumatic_solenoid_delay_s: 0.0      # seed 000 assumes the flow it asks for (its phase lag compensates delay)
    pneumatic_area_type: constant        # seed 000: "area of the air spring is assumed to change negligibly"
    pneumatic_area_m2: 25.0e-4           # seed 000 Table 1: area of cross-section 25e-4 m^2
    pneumatic_volume_m3: 0.000325        # seed 000 Table 1: volume of air spring 3.25e-4 m^3
    pneumatic_polytropic_index: 1.4      # seed 000: "process is assumed adiabatic"
    # Seed 000 Table 1 gives 7e5 Pa with 178 kg and 25e-4 m^2: 7e5 * 25e-4 = 1750 N = 178 kg * 9.83 m/s^2, so the
    # 7e5 Pa is the gauge pressure carrying the load (its eq. 1). We set the load to m_s g exactly:
    pneumatic_static_load_n: 1745.58     # N, 178 kg * 9.80665 m/s^2 (P0 = 6.98e5 Pa gauge, 7.996e5 Pa absolute)
    pneumatic_atmospheric_pressure_pa: 101325.0
    pneumatic_gas_constant_j_per_kg_k: 286.9   # seed 000 Table 1: specific gas constant 286.9 J/(kg K)
    pneumatic_temperature_k: 300.0             # seed 000 Table 1: temperature 300 K
    # The seed's natural frequency, 0.52 Hz (section 4.1), does not follow from Table 1: n P0 A^2 / V0 =
    # 21.5 kN/m gives 1.75 Hz with 178 kg (1.48 Hz isothermal). We keep Table 1 and report the difference.
    # Table 1's "spring height 140 mm" is not used: V0 and A are given directly.
    pneumatic_supply_pressure_pa: 1.2e6  # Pa, not used in mass_flow mode (must exceed P0)
    pneumatic_substeps: 10

/**/controller:
  ros__parameters:
    type: mass_flow_velocity             # | mass_flow_sinusoidal | passive
    # mdot = k (v_base - v_s). k = -P0 A / (R T0) = -0.02322 kg/m keeps the pressure constant (zero
    # transmissibility, the seed's eq. 14 target; the sign is negative in our convention: air out while the
    # base rises). The seed's c_1 is lost; we take half of it, which halves the effective stiffness:
    mass_flow_gain_kg_per_m: -0.0116
    mass_flow_base: unsprung             # the wheel is the air spring's base (seed 000 senses the unsprung mass)
    # mdot = G sin(w t - phi): G = P0 A Y w / (R T0) cancels the base motion at the road frequency (seed 000
    # eq. 15-17 rebuilt): 0.02322 kg/m * 0.005 m * 2 pi 1.75 Hz = 1.277e-3 kg/s; phi = pi/2 ("negative feedback",
    # velocity leads displacement by 90 degrees). Change G and f with the road frequency.
    mass_flow_amplitude_kg_s: 0.001277
    mass_flow_frequency_hz: 1.75
    mass_flow_phase_lag_rad: 1.5707963267948966
    mass_flow_start_time_s: 0.0
