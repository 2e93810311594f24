# One object off the line of sight, for the gaze and grasp rostests (test/ros/servo.test).
# The head looks at the table's origin; the box stands about 130 px to the right of the image centre.
description: one cereal box off-centre
head: {look_at: [0.0, 0.0, 0.0]}
objects:
  - {object: cereal_box, name: box, x: 0.06, y: -0.12, yaw_deg: 20}
