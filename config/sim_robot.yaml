# The exploration mission on the simulated robot, in one process: the simulator stands in for
# the robot (UTM-30LX, Xtion Pro Live, differential drive), SLAM localises it with the laser and
# maps for navigation, the angle grid maps what the camera saw in the panoramas, the
# exploration manager chooses where to capture the next panorama on the angle grid and the
# navigator drives there on SLAM's map, the detector and the fusion find objects.
#
#   build/bin/vantage explore                       (sets world, planner, bins ... and the
#                                                    run folder; see vantage explore --help)
#   build/bin/vantage run config/sim_robot.yaml     (the same, with the values below)
#
# Every component reads simulated time from the simulation executor (use_sim_time).
# config/robot_sim.yaml and config/base_station.yaml split the same mission across the robot and
# a base station (vantage explore --role robot|base).
container:
  name: sim_robot
  executor: simulation
  real_time_factor: 0.0
parameters:
  use_sim_time: true
  # The RGB-D camera, once for all: what the simulator renders, what the angle grid takes from a
  # panorama and what the planners expect a panorama to see. An ASUS Xtion Pro Live: 58 degrees
  # wide; its data sheet gives depth from 0.8 to 3.5 m, it measures farther with more noise, and
  # the seed's mapper reads it to 5 m.
  camera: {hfov: 1.0122909661567112, depth_min: 0.8, depth_max: 5.0}
components:
  - class: vantage::hw::SimWorld
    name: sim_world
    parameters:
      world: perch_office
      trial: 1
      seed: 1
      # SLAM's map frame starts at the odom frame: with odometry starting at the start pose,
      # the map is in world coordinates and comparable with the ground truth.
      odometry: {start_at_world_pose: true}
      # The Xtion streams 30 Hz; a panorama stitches a frame every 5 degrees of its 0.25 rad/s
      # turn (one in 4 at 10 Hz, one in 11 at 30 Hz), and rendering the frames in between is
      # most of the simulated camera's cost. 10 Hz is what a driver's frame skip would give.
      camera: {rate: 10.0}
  - class: vantage::mapping::Slam
    name: slam
    parameters:
      # The UTM-30LX's 1081 beams are 0.25 degrees apart, four to a 5 cm cell at 3 m: matching
      # every third beam localises as well or better (the likelihood of 1081 correlated beams is
      # overconfident) at a third of the cost; every beam still goes into the map. A turn in
      # place is matched every radian rather than every half: a panorama turn gives the 270
      # degree laser little new, and the matches of each turn were the largest cost of a
      # mission. BENCHMARKS.md, "Mission speed", has the measurements.
      lskip: 2
      angularUpdate: 1.0
  - class: vantage::mapping::AngleGridMapper
    name: angle_grid_mapper
    parameters:
      bins: 4
  - class: vantage::mapping::PanoramaCapture
    name: panorama_capture
  - class: vantage::mapping::PanoramaMap3D
    name: panorama_map3d
  - class: vantage::perception::DetectorNode
    name: detector
    parameters:
      backend: sim
  - class: vantage::perception::FusionNode
    name: fusion
  - class: vantage::planner::NavigatorNode
    name: navigator
  - class: vantage::planner::ExplorationManagerNode
    name: exploration_manager
    parameters:
      planner: csqmi
