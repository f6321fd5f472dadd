# The quarter-car loop: recorder, road, controller, actuator and plant, one process each.
#
# Full ROS 2 install:   ros2 launch suspension_ros quarter_car.launch.yaml [scenario:=FILE] [bag:=DIR] ...
# Here (no launch):     suspension-launch launch/quarter_car.launch.yaml [scenario:=FILE] [bag:=DIR] ...
#                       (the same command lines as launch_ros builds; see suspension_ros/cli/launch.py)
#
# Every node reads the scenario file and gets loop_mode and use_sim_time; values given here come
# after the file and win over it (launch_ros writes them to a params file keyed by the node's full
# name). In lock-step the plant owns /clock, so every node uses sim time (use_sim_time follows
# loop_mode unless given), and the plant starts step 0 only once road generator, controller,
# actuator and recorder all subscribe plant/state (min_state_subscribers: 4).
#
# Real time until stopped:  loop_mode:=real_time  with duration_s: 0.0 in the scenario, and stop
# with Ctrl-C (or suspension-launch --duration S, which stops the recorder last).
launch:
  - arg:
      name: scenario
      default: $(find-pkg-share suspension_ros)/config/quarter_car_bump.yaml
      description: scenario params file (one ros__parameters section per node, shared values under /**)
  - arg:
      name: namespace
      default: ''
      description: namespace of the whole corner, e.g. /front_left (empty - the root namespace)
  - arg:
      name: loop_mode
      default: lock_step
      description: lock_step (deterministic, the plant owns /clock) or real_time (1 kHz steady timers)
      choice:
        - value: lock_step
        - value: real_time
  - arg:
      name: use_sim_time
      default: $(equals $(var loop_mode) lock_step)
      description: nodes follow /clock (default - true in lock_step, false in real_time)
  - arg:
      name: controller
      default: ''
      description: controller type, passive or skyhook (empty - keep the scenario file's)
  - arg:
      name: bag
      default: ''
      description: bag folder to create (empty - the recorder's default, bag_<date>_<time> in the working directory)

  # First, so that it is subscribed before the plant publishes step 0.
  - node:
      pkg: suspension_ros
      exec: bag_recorder
      name: bag_recorder
      namespace: $(var namespace)
      output: screen
      param:
        - from: $(var scenario)
        - name: loop_mode
          value: $(var loop_mode)
        - name: use_sim_time
          value: $(var use_sim_time)
        # Quoted: launch_ros reads a substituted value as YAML; the quotes keep it a string, also
        # when empty (an empty value is no YAML value and launch_ros rejects it).
        - name: bag_path
          value: "'$(var bag)'"

  - node:
      pkg: suspension_ros
      exec: road_generator
      name: road_generator
      namespace: $(var namespace)
      output: screen
      param:
        - from: $(var scenario)
        - name: loop_mode
          value: $(var loop_mode)
        - name: use_sim_time
          value: $(var use_sim_time)

  # The controller twice: with the scenario's type, or with the one given as controller:=TYPE.
  # (A parameter cannot be left out conditionally, a node can. The "_" keeps both operands of
  # equals non-empty: an empty quoted operand is not read as an empty string by every launch
  # release.)
  - node:
      if: $(equals _$(var controller) _)
      pkg: suspension_ros
      exec: controller
      name: controller
      namespace: $(var namespace)
      output: screen
      param:
        - from: $(var scenario)
        - name: loop_mode
          value: $(var loop_mode)
        - name: use_sim_time
          value: $(var use_sim_time)
  - node:
      unless: $(equals _$(var controller) _)
      pkg: suspension_ros
      exec: controller
      name: controller
      namespace: $(var namespace)
      output: screen
      param:
        - from: $(var scenario)
        - name: loop_mode
          value: $(var loop_mode)
        - name: use_sim_time
          value: $(var use_sim_time)
        - name: type
          value: $(var controller)

  - node:
      pkg: suspension_ros
      exec: actuator
      name: actuator
      namespace: $(var namespace)
      output: screen
      param:
        - from: $(var scenario)
        - name: loop_mode
          value: $(var loop_mode)
        - name: use_sim_time
          value: $(var use_sim_time)

  # Last: in lock-step it waits for its peers and then drives every step.
  - node:
      pkg: suspension_ros
      exec: quarter_car_plant
      name: quarter_car_plant
      namespace: $(var namespace)
      output: screen
      param:
        - from: $(var scenario)
        - name: loop_mode
          value: $(var loop_mode)
        - name: use_sim_time
          value: $(var use_sim_time)
        # road_generator, controller, actuator and bag_recorder
        - name: min_state_subscribers
          value: 4
