# The simulated robot alone in perch_office, in real time: drive it by publishing
# geometry_msgs/Twist on /cmd_vel (it stops 0.5 s after the last command).
#   build/bin/vantage run config/sim_teleop.yaml
#   build/bin/vantage topic hz /scan                     (in a second terminal: 40 Hz)
#   build/bin/vantage topic hz /camera/rgb/image_raw     (30 Hz; the camera renders while
#                                                         someone subscribes)
# The simulation executor owns simulated time and publishes it on /clock; every component
# reads it (use_sim_time).
container:
  name: sim_robot
  executor: simulation
  real_time_factor: 1.0
parameters:
  use_sim_time: true
components:
  - class: vantage::hw::SimWorld
    name: sim_world
    parameters:
      world: perch_office
      trial: 1
      seed: 1
