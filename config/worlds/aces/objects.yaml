# Objects placed in the ACES building (world frame of map.yaml: metres, radians). Spots are free
# cells 0.45-0.8 m from a wall, each object facing away from it (into the corridor).
objects:
  - {name: chair, class: chair, box: [0.5, 0.5], height: 0.9, colour: [170, 40, 36], texture: checker, sides: [front]}
  - {name: bench, class: bench, box: [0.45, 1.4], height: 0.45, colour: [120, 84, 50], texture: stripes, sides: [front, back]}
  - {name: umbrella, class: umbrella, cylinder: 0.12, height: 0.95, colour: [30, 60, 150], texture: stripes, sides: all}
  - {name: plant, class: potted plant, cylinder: 0.25, height: 1.1, colour: [46, 128, 56], texture: noise, sides: all}
  - {name: teddy, class: teddy bear, cylinder: 0.18, height: 0.42, colour: [140, 92, 52], texture: dots, sides: [front]}
placements:
  - poses:
      chair: [9.22, 40.33, -0.46]
      bench: [40.58, 50.03, -1.57]
      umbrella: [29.83, 40.23, 3.14]
      plant: [9.43, 48.43, 3.14]
      teddy: [21.93, 50.62, -1.57]
  - poses:
      chair: [46.78, 18.12, 0.00]
      bench: [30.28, 17.43, 1.57]
      umbrella: [29.12, 48.93, 0.00]
      plant: [48.23, 43.83, -2.68]
      teddy: [10.33, 51.83, 3.14]
  - poses:
      chair: [31.03, 17.62, -2.68]
      bench: [46.73, 7.78, -0.46]
      umbrella: [28.58, 39.58, 0.00]
      plant: [13.62, 29.93, 1.57]
      teddy: [20.88, 7.62, 2.03]
