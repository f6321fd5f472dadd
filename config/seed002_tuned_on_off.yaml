# Seed 002: the pressure law and the on/off valve pairs of config/seed002_air_suspension.yaml
# (50 ms solenoid delay), tuned. Made on 2026-12-17 by (docs/tuning.md, "The seeds, tuned"):
#   suspension-tune config/seed002_air_suspension.yaml \
#       --param controller:pressure_control_skyhook_n_s_per_m=0:6000 \
#       --param controller:pressure_control_stiffness_n_per_m=0:16000 \
#       --param controller:pressure_control_damping_n_s_per_m=0:2800 \
#       --param actuator:pneumatic_on_off_low_rate_n_per_s=1:100 \
#       --param actuator:pneumatic_on_off_high_rate_n_per_s=100:2000 \
#       --objective rms_body_acceleration_m_s2 \
#       --constraint 'rms_dynamic_tire_load_n<=240.9' \
#       --constraint 'mptp_suspension_travel_m<=0.0519' \
#       --passive-set actuator:pneumatic_command_mode:=valve_opening \
#       --workers 2 --popsize 5 --maxiter 20 \
#       --out config/seed002_tuned_on_off.yaml --pareto out/front002
# Objective: the thesis's RMS body acceleration (Table 4.6). Constraints: its RMS dynamic tire
# force and MPTP suspension travel (Tables 4.7-4.8) at most passive's (240.88 N, 0.05189 m, the
# valves shut). The on/off rate thresholds are tuned too: seed 002 section 3.2.1 leaves them to
# experiment. 571 runs, 6 min with 2 workers. RMS a_s 0.571 m/s^2 (the file's gains 0.805,
# passive 0.736): +22.5 % over passive (the thesis, Table 4.6 simulation: +17.9 %).
#
# suspension-tune: tuned over config/seed002_air_suspension.yaml
# objective: rms_body_acceleration_m_s2
# constraints (met): rms_dynamic_tire_load_n<=240.9, mptp_suspension_travel_m<=0.0519
# An overlay: give it after the scenario,
#   suspension-sim config/seed002_air_suspension.yaml THIS_FILE
#   suspension-launch launch/quarter_car.launch.yaml scenario:=config/seed002_air_suspension.yaml params_overlay:=THIS_FILE
/**/controller:
  ros__parameters:
    pressure_control_skyhook_n_s_per_m: 166.0044393092389
    pressure_control_stiffness_n_per_m: 828.7363850601205
    pressure_control_damping_n_s_per_m: 186.51356518651139
/**/actuator:
  ros__parameters:
    pneumatic_on_off_low_rate_n_per_s: 59.729877148732086
    pneumatic_on_off_high_rate_n_per_s: 1858.0771365561109
