# Two pairs of touching objects (paper III-C): each second object is placed by next_to so that the two
# touch along the given direction. Format: include/neurodyn/sim/scenario.h.
description: two pairs of objects in contact
head: {look_at: [0.05, 0.0, 0.0]}
objects:
  - {object: cola_can, x: 0.08, y: 0.12, yaw_deg: 10}
  - {object: book_red, yaw_deg: -15, next_to: {name: cola_can, direction_deg: -90}}
  - {object: soccer_ball, x: -0.04, y: -0.20}
  - {object: blue_mug, yaw_deg: 120, next_to: {name: soccer_ball, direction_deg: -60}}
