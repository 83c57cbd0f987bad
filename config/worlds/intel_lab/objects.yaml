# Objects placed in the Intel Research Lab (world frame of map.yaml: metres, radians). Spots are
# free cells 0.45-0.8 m from a wall, each object facing away from it (into the corridor).
objects:
  - {name: chair, class: chair, box: [0.5, 0.5], height: 0.9, colour: [40, 86, 158], texture: checker, sides: [front]}
  - {name: plant, class: potted plant, cylinder: 0.22, height: 0.85, colour: [52, 120, 50], texture: noise, sides: all}
  - {name: backpack, class: backpack, box: [0.2, 0.32], height: 0.45, colour: [222, 110, 30], texture: stripes, sides: [front]}
  - {name: suitcase, class: suitcase, box: [0.25, 0.45], height: 0.65, colour: [150, 30, 40], texture: stripes, sides: [front]}
  - {name: tv, class: tv, box: [0.08, 1.0], height: 0.6, z: 0.55, colour: [22, 22, 26], texture: noise, sides: [front]}
placements:
  - poses:
      chair: [34.08, 20.43, 0.00]
      plant: [25.28, 11.43, -1.11]
      backpack: [27.23, 30.62, 1.57]
      suitcase: [17.48, 8.28, -2.68]
      tv: [17.48, 29.33, -1.11]
  - poses:
      chair: [25.53, 8.78, 0.00]
      plant: [9.43, 27.38, -2.36]
      backpack: [34.88, 13.33, -0.79]
      suitcase: [12.73, 7.78, -2.36]
      tv: [15.83, 24.98, -2.36]
  - poses:
      chair: [31.28, 24.48, 1.11]
      plant: [17.32, 9.38, -2.36]
      backpack: [31.62, 14.73, 0.00]
      suitcase: [16.18, 24.68, -0.79]
      tv: [26.43, 8.83, -2.36]
