# aces: the ACES building, University of Texas at Austin, as mapped from its Freiburg SLAM log
# (0.05 m cells; CC-BY 1.0: see LICENCE.txt). Unknown space is a wall. objects.yaml places five
# COCO objects along the corridors in three placements.
name: aces
map: map.yaml
wall_height: 3.0
start: [29.03, 30.98, 0.0]
