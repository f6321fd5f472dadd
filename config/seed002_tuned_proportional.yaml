# Seed 002: the pressure law of config/seed002_air_suspension.yaml with the proportional valve
# instead of the on/off pairs (50 ms solenoid delay), tuned. Made on 2026-12-17 by
# (docs/tuning.md, "The seeds, tuned"):
#   suspension-tune config/seed002_air_suspension.yaml \
#       --set actuator:pneumatic_valve_type:=proportional \
#       --param controller:pressure_control_skyhook_n_s_per_m=0:6000 \
#       --param controller:pressure_control_stiffness_n_per_m=0:32000 \
#       --param controller:pressure_control_damping_n_s_per_m=0:2800 \
#       --param actuator:pneumatic_proportional_band_n=50:2000 \
#       --objective rms_body_acceleration_m_s2 \
#       --constraint 'rms_dynamic_tire_load_n<=240.9' \
#       --constraint 'mptp_suspension_travel_m<=0.0519' \
#       --passive-set actuator:pneumatic_command_mode:=valve_opening \
#       --workers 2 --popsize 5 --maxiter 15 \
#       --out config/seed002_tuned_proportional.yaml --pareto out/front002p
# Objective and constraints as config/seed002_tuned_on_off.yaml. The stiffness bound is twice the
# air spring's 16 kN/m: over [0, 16000] the search ended on 16000 (keep the whole spring rate),
# so it may also stiffen the spring. 368 runs, 3 min with 2 workers. RMS a_s 0.520 m/s^2 (the
# file's gains 0.590, passive 0.736): +29.4 % over passive (the thesis, Table 4.6: +17.9 %).
# The valve type is the --set of the command, written here (the tuner leaves --set values out)
# so that the file is the whole change.
#
# suspension-tune: tuned over config/seed002_air_suspension.yaml
# objective: rms_body_acceleration_m_s2
# constraints (met): rms_dynamic_tire_load_n<=240.9, mptp_suspension_travel_m<=0.0519
# the runs also had --set actuator:pneumatic_valve_type:=proportional (added below by hand)
# An overlay: give it after the scenario,
#   suspension-sim config/seed002_air_suspension.yaml THIS_FILE
#   suspension-launch launch/quarter_car.launch.yaml scenario:=config/seed002_air_suspension.yaml params_overlay:=THIS_FILE
/**/controller:
  ros__parameters:
    pressure_control_skyhook_n_s_per_m: 4145.438946659609
    pressure_control_stiffness_n_per_m: 26366.081847731886
    pressure_control_damping_n_s_per_m: 1767.360142361067
/**/actuator:
  ros__parameters:
    pneumatic_valve_type: proportional  # the --set of the tuning (see the header)
    pneumatic_proportional_band_n: 1151.3666411167917
