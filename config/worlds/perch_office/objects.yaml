# Objects of perch_office (world frame of map.yaml: metres, radians).
# Clutter has class "" (an obstacle only); the five COCO objects are recognisable from their
# front side only (the object's +x axis) and are posed per trial under `placements`, so that
# each can be seen well only from some viewpoints (trial 1: the tennis racket faces into the
# dead-end corridor at the top, as in the paper's Fig. 5).
objects:
  # Lab: desks along the walls, a cubicle partition, cabinets, a stack of boxes.
  - {name: desk_1, box: [1.6, 0.8], height: 0.75, colour: [176, 146, 104], pose: [0.0, -4.55, 0.0]}
  - {name: desk_2, box: [1.6, 0.8], height: 0.75, colour: [176, 146, 104], pose: [1.7, -4.55, 0.0]}
  - {name: desk_3, box: [1.6, 0.8], height: 0.75, colour: [176, 146, 104], pose: [5.6, -4.55, 0.0]}
  - {name: desk_4, box: [1.6, 0.8], height: 0.75, colour: [176, 146, 104], pose: [7.3, -4.55, 0.0]}
  - {name: desk_5, box: [1.6, 0.8], height: 0.75, colour: [176, 146, 104], pose: [0.6, 3.05, 0.0]}
  - {name: desk_6, box: [1.6, 0.8], height: 0.75, colour: [176, 146, 104], pose: [6.4, 3.05, 0.0]}
  - {name: partition_1, box: [2.4, 0.06], height: 1.4, colour: [88, 98, 120], pose: [0.85, -3.3, 0.0]}
  - {name: partition_2, box: [0.06, 1.6], height: 1.4, colour: [88, 98, 120], pose: [4.6, 2.6, 0.0]}
  - {name: cabinet_1, box: [0.5, 1.2], height: 1.2, colour: [150, 152, 158], pose: [-1.7, -2.6, 0.0]}
  - {name: cabinet_2, box: [1.0, 0.5], height: 1.8, colour: [150, 152, 158], pose: [8.3, 3.2, 0.0]}
  - {name: boxes_1, box: [0.6, 0.4], height: 0.5, colour: [170, 128, 78], pose: [6.0, -0.5, 0.3]}
  - {name: boxes_2, box: [0.5, 0.5], height: 0.9, colour: [160, 120, 72], pose: [8.6, -4.7, 0.0]}
  - {name: trolley, box: [0.9, 0.5], height: 0.95, colour: [70, 70, 76], pose: [-1.4, 1.0, 1.5708]}
  # Offices along the top.
  - {name: office_a_desk, box: [1.4, 0.7], height: 0.75, colour: [176, 146, 104], pose: [-1.1, 4.3, 0.0]}
  - {name: office_a_shelf, box: [0.4, 1.0], height: 1.8, colour: [120, 96, 70], pose: [1.55, 4.6, 0.0]}
  - {name: office_b_desk, box: [1.4, 0.7], height: 0.75, colour: [176, 146, 104], pose: [3.1, 4.3, 0.0]}
  # Corridors.
  - {name: printer, box: [0.6, 0.6], height: 1.0, colour: [225, 225, 220], pose: [-5.25, 4.8, 0.0]}
  - {name: bin, cylinder: 0.2, height: 0.5, colour: [40, 110, 60], pose: [2.0, 7.35, 0.0]}
  - {name: store_boxes, box: [0.8, 0.6], height: 1.0, colour: [170, 128, 78], pose: [-3.0, -6.2, 0.0]}
  # Meeting room and lounge.
  - {name: meeting_table, cylinder: 0.6, height: 0.74, colour: [118, 80, 50], pose: [12.0, -2.2, 0.0]}
  - {name: whiteboard, box: [0.06, 1.6], height: 1.1, z: 0.8, colour: [245, 245, 245], pose: [9.42, -4.0, 0.0]}
  - {name: sofa, box: [2.0, 0.9], height: 0.8, colour: [60, 70, 112], pose: [12.4, 4.1, 0.0]}
  - {name: counter, box: [2.4, 0.6], height: 0.9, colour: [200, 200, 196], pose: [13.0, 1.15, 0.0]}
  - {name: fridge_block, box: [0.7, 0.7], height: 1.8, colour: [230, 230, 232], pose: [14.1, 2.0, 0.0]}

  # The five COCO objects (front = recognisable side = the object's +x face).
  - {name: racket, class: tennis racket, box: [0.04, 0.30], height: 0.68, colour: [196, 36, 40],
     texture: stripes, sides: [front]}
  - {name: chair, class: chair, box: [0.5, 0.5], height: 0.9, colour: [36, 84, 160],
     texture: checker, sides: [front]}
  - {name: suitcase, class: suitcase, box: [0.25, 0.45], height: 0.65, colour: [226, 176, 28],
     texture: stripes, sides: [front]}
  - {name: tv, class: tv, box: [0.08, 1.0], height: 0.6, z: 0.75, colour: [22, 22, 26],
     texture: noise, sides: [front]}
  - {name: teddy, class: teddy bear, cylinder: 0.18, height: 0.42, colour: [140, 92, 52],
     texture: dots, sides: [front]}

placements:
  - # trial 1: the racket leans on the north wall near the dead end, facing into the corridor.
    poses:
      racket: [9.5, 7.56, -1.5708]
      chair: [7.6, -1.0, 3.1416]
      suitcase: [5.5, 4.3, 3.1416]
      tv: [14.45, -2.2, 3.1416]
      teddy: [10.0, 4.2, -0.7854]
  - # trial 2: the racket stands at the dead end facing back along the corridor.
    poses:
      racket: [10.97, 6.8, 3.1416]
      chair: [-0.3, 5.2, -1.5708]
      suitcase: [-5.45, 1.0, 0.0]
      tv: [12.2, 4.53, -1.5708]
      teddy: [13.9, -4.6, 2.3562]
  - # trial 3: objects turned towards walls and corners.
    poses:
      racket: [-5.58, 6.7, 0.0]
      chair: [2.2, -1.6, 0.0]
      suitcase: [13.9, -0.1, 2.3562]
      tv: [-1.9, 4.6, 0.0]
      teddy: [-4.5, -6.3, 1.5708]
    start: [-4.75, 3.0, -1.5708]
  - # trial 4: objects in the open lab, facing away from its entrances.
    poses:
      racket: [8.95, 0.0, 3.1416]
      chair: [1.2, 0.4, 1.5708]
      suitcase: [3.9, -4.7, 1.5708]
      tv: [7.3, -4.55, 1.5708]
      teddy: [4.0, 5.3, -1.5708]
