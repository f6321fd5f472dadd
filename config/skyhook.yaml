# Overlay: skyhook instead of the scenario's controller. Give it after the scenario file:
#   suspension-sim config/quarter_car_bump.yaml config/skyhook.yaml
#   ros2 run suspension_ros controller --ros-args --params-file config/quarter_car_bump.yaml \
#       --params-file config/skyhook.yaml
# (A plain -p type:=skyhook on the command line is applied as a "/**" entry and loses against a
# file that sets /**/controller type; a later params file wins.)
/**/controller:
  ros__parameters:
    type: skyhook
