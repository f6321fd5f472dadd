# PID on "body minus road", as seed 003 uses it (Research on Truck Active Suspension Systems
# Effectiveness with Auxiliary Hydraulic Cylinders, section 2: "the feedback signal ... is the deviation
# between the vehicle body displacement and road irregularities"), on seed 003's truck quarter car over
# its 17.5 cm step (section 4, Fig. 10).
#
# Truck parameters, seed 003 section 2 (below eq. 1): m = 1300 kg, m_1 = 200 kg, C = 220000 N/m,
# C_L = 29000 N/m, K = 3500 "Ns/m^2", K_L = 3500 "Ns/m^2". Read as printed, the tire (C_L) would be
# softer than the spring and the static tire deflection (1500 kg * g / 29000 N/m) half a metre; we take
# C and C_L as swapped: spring 29000 N/m, tire 220000 N/m. The check: with the swap the passive body
# peak over this step is 269 mm here vs 263.1 mm in seed 003 Table 1 (A_1, passive), and the body mode
# damping ratio 3500 / (2 sqrt(29000 * 1300)) = 0.285 is near seed 003's logarithmic-decrement 0.260.
# K and K_L are dampings in N*s/m (the "Ns/m^2" is a unit typo). The linear damper stands in for
# seed 003's measured curve (Fig. 6-7).
#
# Gains. Seed 003 gives k_P = 0.002, k_D = 0.002, k_I = 0.026 (section 2), but its PID drives the
# servo-valve displacement X (m) of a hydraulic cylinder whose force integrates the valve flow (eq. 2-6),
# and the flow scale Q_dn / dP_dn of eq. 5 is not given: those gains cannot be converted to a force
# command. This file uses our force gains with the ideal force actuator (a 20 ms lag stands for the
# slower hydraulic force build-up). F = -(k_p e + k_i int e dt + k_d de/dt), e = z_s - z_r.
# Offline, 5 s (passive: -p controller:type:=passive):
#   first body peak 201 mm vs 269 mm passive (-25 %; seed 003 Table 1: -16.7 %),
#   time to stay within 5 % of the step 1.0 s vs 2.8 s (seed 003: damping time 1.61 s -> 0.92 s),
#   RMS body acceleration -4 %, but the peak body acceleration rises (12.2 vs 10.7 m/s^2: the derivative
#   of z_s - z_r sees the step's road rate), where seed 003 Table 2 reports -45 %. Not a reproduction of
#   seed 003's numbers: its hydraulic actuator and damper curve are not modelled here.
/**:
  ros__parameters:
    time_step_s: 0.001        # s
    duration_s: 5.0           # s

/**/road_generator:
  ros__parameters:
    profile: step
    start_time_s: 0.5         # s
    step_height_m: 0.175      # m, seed 003 section 4: 17.5 cm step
    step_rise_time_s: 0.01    # s, our choice (a real tire rolls onto a step in a finite time)

/**/quarter_car_plant:
  ros__parameters:
    sprung_mass_kg: 1300.0              # seed 003: m
    unsprung_mass_kg: 200.0             # seed 003: m_1
    spring_stiffness_n_per_m: 29000.0   # seed 003: C_L as printed (swapped, see above)
    damping_n_s_per_m: 3500.0           # seed 003: K
    tire_stiffness_n_per_m: 220000.0    # seed 003: C as printed (swapped, see above)
    tire_damping_n_s_per_m: 3500.0      # seed 003: K_L
    tire_lift_off: true

/**/actuator:
  ros__parameters:
    type: ideal
    time_constant_s: 0.02     # s, our stand-in for the hydraulic force build-up
    max_force_n: 10000.0      # N
    max_force_rate_n_per_s: 1.0e6

/**/controller:
  ros__parameters:
    type: pid
    pid_feedback: body_minus_road       # e = z_s - z_r (seed 003)
    pid_kp_n_per_m: 5000.0              # N/m
    pid_ki_n_per_m_s: 5000.0            # N/(m*s)
    pid_kd_n_s_per_m: 5000.0            # N*s/m
    pid_output_limit_n: 10000.0         # N
    pid_derivative_filter_time_constant_s: 0.0   # s, no filter
