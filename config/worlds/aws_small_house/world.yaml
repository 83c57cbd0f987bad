# aws_small_house: the AWS RoboMaker small house (map and model list from
# aws-robotics/aws-robomaker-small-house-world, MIT-0: see LICENSE). Furniture that the lidar map
# drew as walls is carved out and stands as the objects of objects.yaml.
name: aws_small_house
map: map.yaml
wall_height: 2.6
carve_objects: 0.1
start: [-1.0, -0.5, 0.0]
appearance:
  wall_colour: [226, 218, 204]
  floor_colour: [150, 116, 84]
  ceiling_colour: [244, 242, 238]
