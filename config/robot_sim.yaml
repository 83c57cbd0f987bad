# The robot's side of the exploration mission split across the robot and a base station
# (config/base_station.yaml), the simulated robot standing in for the real one: the simulator
# (UTM-30LX, Xtion Pro Live, differential drive), SLAM, the angle-grid mapper, panorama capture
# and the navigator with its safety stop. Everything that keeps the robot safe runs here: the
# navigator makes the velocity commands from SLAM's map and the laser, and stops at its goal
# when no new goal comes. The base station sends goals and learns the rest over DDS.
#
#   build/bin/vantage explore --role robot --real-time-factor 3     (on the robot)
#   build/bin/vantage explore --role base --out DIR                 (on the base station)
#
# Both sides take the same mission options (--world, --trial, --planner, --seed ...). Simulated
# time crosses the link: this side's simulation executor publishes /clock, paced by
# --real-time-factor so that the base station keeps up. On a real robot, its drivers (the
# laser's, the camera's, the base's) take SimWorld's place, and time is the system clock.
container:
  name: robot
  executor: simulation
  real_time_factor: 1.0
parameters:
  use_sim_time: true
  # The RGB-D camera, once for all (the same on both sides: config/sim_robot.yaml says why).
  camera: {hfov: 1.0122909661567112, depth_min: 0.8, depth_max: 5.0}
components:
  - class: vantage::hw::SimWorld
    name: sim_world
    parameters:
      world: perch_office
      trial: 1
      seed: 1
      odometry: {start_at_world_pose: true}
      camera: {rate: 10.0}
      # The truth for the base station's evaluation (the path, SLAM's error once a second):
      # 10 Hz rather than the 50 Hz of the odometry, a fifth of the bytes on the link.
      ground_truth_rate: 10.0
  - class: vantage::mapping::Slam
    name: slam
    parameters:
      lskip: 2
      angularUpdate: 1.0
  - class: vantage::mapping::AngleGridMapper
    name: angle_grid_mapper
    parameters:
      bins: 4
      # Over the radio the grid goes as tile updates; a full snapshot (for a base station that
      # joins late or lost updates) goes once a minute, and only when the grid changed.
      full_period_s: 60.0
  - class: vantage::mapping::PanoramaCapture
    name: panorama_capture
  - class: vantage::mapping::PanoramaLinkSender
    name: panorama_link
  - class: vantage::planner::NavigatorNode
    name: navigator
