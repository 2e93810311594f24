# The two-machine test's table (test/cli/test_two_machines.sh): the cereal box of scenario gaze, about
# 80 px right of the image centre, and a blue mug about 150 px left of it.
description: a cereal box and a mug, both off the line of sight
head: {look_at: [0.0, 0.0, 0.0]}
objects:
  - {object: cereal_box, name: box, x: 0.06, y: -0.12, yaw_deg: 20}
  - {object: blue_mug, name: mug, x: -0.02, y: 0.17, yaw_deg: 0}
