# The box of scenario gaze, which after 25 s slides 25 cm across the table at 5 cm/s, and a
# hand that then hovers over part of it for 1 s (test/ros/servo_gaze.test: centring, recognition lost,
# following a sliding object, an occluding distractor).
description: one cereal box off-centre that slides at 5 cm/s from t = 25 s; a hand hovers over it at 41 s
head: {look_at: [0.0, 0.0, 0.0]}
objects:
  - {object: cereal_box, name: box, x: 0.06, y: -0.12, yaw_deg: 20,
     path: {speed: 0.05, start_s: 25.0, points: [[0.06, 0.13]]}}
  # fingers towards +y; the fingertips reach y = 0.10, over the near third of the box (its footprint
  # spans y = 0.03 .. 0.23 there), 9 cm above its top. Arrives at 41 s, hovers 1 s, leaves.
  - object: hand
    x: 0.06
    y: -0.75
    z: 0.12
    yaw_deg: 90
    path:
      speed: 0.15
      start_s: 36.0
      points:
        - {x: 0.06, y: -0.01, z: 0.12, wait_s: 1.0}
        - [0.06, -0.75, 0.12]
