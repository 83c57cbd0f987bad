# The base station's side of the exploration mission split across the robot
# (config/robot_sim.yaml) and a base station: the exploration manager and its planner, the
# detector, the fusion of detections into the object map, the 3D map of the panoramas, and the
# run's evaluation and outputs (vantage explore --role base --out DIR writes the run folder).
# It runs on the robot's simulated time (/clock, use_sim_time) and takes from the link the
# angle grid (tile updates), the panoramas (compressed), the capture and navigation status and
# the robot's transforms; it sends goals, capture requests and the mission's status.
container:
  name: base_station
  executor: single_threaded
parameters:
  use_sim_time: true
  camera: {hfov: 1.0122909661567112, depth_min: 0.8, depth_max: 5.0}
components:
  - class: vantage::mapping::PanoramaLinkReceiver
    name: panorama_link
  # The panoramas decoded on this side: the consumers read them from panorama/received, so
  # that they do not subscribe the robot's raw panorama topic across the link.
  - class: vantage::mapping::PanoramaMap3D
    name: panorama_map3d
    remappings: {panorama: panorama/received}
  - class: vantage::perception::DetectorNode
    name: detector
    remappings: {panorama: panorama/received}
    parameters:
      backend: sim
  - class: vantage::perception::FusionNode
    name: fusion
    remappings: {panorama: panorama/received}
  - class: vantage::planner::ExplorationManagerNode
    name: exploration_manager
    parameters:
      planner: csqmi
