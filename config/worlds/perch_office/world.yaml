# perch_office: an office after the experiment space of Mox et al. (PERCH, UPenn): a west
# corridor, a dead-end corridor along the top, an open lab with desks and pillars, two small
# offices, a meeting room and a lounge. Map 23 x 16 m at 0.05 m (map.yaml); objects.yaml holds
# the clutter and the 5 COCO objects in 4 placements (trials 1-4).
name: perch_office
map: map.yaml
wall_height: 2.6
start: [-4.75, -4.6, 1.5708]   # bottom of the west corridor, facing north
appearance:
  wall_colour: [212, 206, 194]
  floor_colour: [128, 120, 110]
  ceiling_colour: [238, 238, 234]
