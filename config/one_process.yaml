# Node-specific values of launch/quarter_car.launch.yaml with one_process:=true (not a scenario).
#
# In one process the loop nodes are started by one executable without a node name, so the launch
# file's name/value params become a "/**" section that every node of the process reads, and a
# "/**" value loses against a scenario's "/**/<node>" section. A value meant for one node is
# therefore given in a section of its own, in this file, which the launch file passes after the
# scenario (a later "/**/<node>" section wins; it matches the node in any namespace).
/**/quarter_car_plant:
  ros__parameters:
    # road_generator, controller and actuator (in the loop process) and bag_recorder
    min_state_subscribers: 4
