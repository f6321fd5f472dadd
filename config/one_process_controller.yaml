# controller:=TYPE of launch/quarter_car.launch.yaml with one_process:=true (not a scenario).
# The launch file reads this file with allow_substs: true, so the var substitution below is
# replaced by the launch argument before the process gets the file. See config/one_process.yaml
# for why a "/**/controller" section rather than a name/value param.
/**/controller:
  ros__parameters:
    type: '$(var controller)'
