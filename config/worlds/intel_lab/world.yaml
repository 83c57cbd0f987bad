# intel_lab: the Intel Research Lab, Seattle, as mapped from its Freiburg SLAM log (0.05 m cells;
# CC-BY 1.0: see LICENCE.txt). Rays through windows into unknown space stay solid: unknown is a
# wall. objects.yaml places five COCO objects along the corridors in three placements.
name: intel_lab
map: map.yaml
wall_height: 2.7
start: [30.03, 24.78, 0.0]
