# Seed 003: the PID on the spool of config/seed003_hydraulic_truck.yaml (body minus road, the
# cylinder with our valve, spool lag and bypass), tuned. Made on 2026-12-17 by (docs/tuning.md,
# "The seeds, tuned"):
#   suspension-tune config/seed003_hydraulic_truck.yaml \
#       --param controller:pid_kp_n_per_m=0:0.004 \
#       --param controller:pid_ki_n_per_m_s=0:0.052 \
#       --param controller:pid_kd_n_s_per_m=0:0.0004 \
#       --objective peak_body_acceleration_m_s2 \
#       --constraint 'max_suspension_travel_m<=0.159' \
#       --passive-set actuator:type:=ideal \
#       --workers 2 --popsize 8 --maxiter 8 \
#       --out config/seed003_tuned_pid.yaml --pareto out/front003
# Objective: the peak |a_s| (registry peak_body_acceleration_m_s2, the size of Table 2's a_1);
# constraint: the largest travel at most the passive truck's (0.1589 m, no cylinder). First run
# over wide bounds, 0 to 10 times the seed's gains (k_P 0:0.02, k_I 0:0.26, k_D 0:0.02, --popsize
# 8 --maxiter 8 --tol 0): every member of the first generation had the same 13.83 m/s^2 (above
# k_D ~ 2e-4 the step's road rate saturates the spool), so the search stopped there at the seed's
# gains; this run is the unsaturated corner of those bounds. 248 runs, 6 min with 2 workers.
# Result: all three gains at 0, i.e. the valve shut: 13.71 m/s^2 against 13.83 with the seed's
# gains (-0.9 %) and 9.72 passive (+41 %; the seed, Table 2: -45 %). Not reachable: the step
# needs far more flow than the valve passes (docs/reproduction.md, seed 003).
#
# suspension-tune: tuned over config/seed003_hydraulic_truck.yaml
# objective: peak_body_acceleration_m_s2
# constraints (met): max_suspension_travel_m<=0.159
# An overlay: give it after the scenario,
#   suspension-sim config/seed003_hydraulic_truck.yaml THIS_FILE
#   suspension-launch launch/quarter_car.launch.yaml scenario:=config/seed003_hydraulic_truck.yaml params_overlay:=THIS_FILE
/**/controller:
  ros__parameters:
    pid_kp_n_per_m: 0.0
    pid_ki_n_per_m_s: 0.0
    pid_kd_n_s_per_m: 1.1871818505330368e-19
