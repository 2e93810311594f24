# Issue 6: the box of scenario gaze, which after 25 s slides 25 cm across the table at 5 cm/s
# (test/ros/servo_gaze.test: centring, recognition lost, following a sliding object).
description: one cereal box off-centre that slides at 5 cm/s from t = 25 s
head: {look_at: [0.0, 0.0, 0.0]}
objects:
  - {object: cereal_box, name: box, x: 0.06, y: -0.12, yaw_deg: 20,
     path: {speed: 0.05, start_s: 25.0, points: [[0.06, 0.13]]}}
