# The overload test's picture (test/cli/test_overload.sh renders it once): the cereal box in the middle of
# the view, where a learn call without a point or region teaches it.
description: one cereal box in the middle of the view
head: {look_at: [0.06, -0.12, 0.03]}
objects:
  - {object: cereal_box, name: box, x: 0.06, y: -0.12, yaw_deg: 20}
