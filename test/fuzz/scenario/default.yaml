# The default workspace: five objects on the table, a ball rolling round a square, and a hand that
# enters from the robot's right, hovers over the mug (occluding it for 2 s), then pushes the tuna can
# 20 cm to the left. Format: include/neurodyn/sim/scenario.h. Times [s], lengths [m].
description: five objects, a moving ball, a hand that occludes and pushes
head: {look_at: [0.12, 0.0, 0.0]}
objects:
  - {object: cereal_box, x: 0.17, y: 0.20, yaw_deg: 20}
  - {object: red_mug, name: mug, x: 0.05, y: -0.10, yaw_deg: -30}
  - {object: tuna_can, x: 0.20, y: -0.10,
     # pushed: starts when the hand's fingertips reach it (t = 8.56 s), at the hand's speed
     path: {speed: 0.15, start_s: 8.56, points: [[0.20, 0.10]]}}
  - {object: water_bottle, x: -0.05, y: 0.17, yaw_deg: 70}
  - {object: tennis_ball, name: ball, x: -0.12, y: -0.22,
     path: {speed: 0.05, loop: true, points: [[-0.12, -0.12], [-0.02, -0.12], [-0.02, -0.22]]}}
  # The hand points along its +x; yaw 90: fingers towards +y, forearm off the table's right edge.
  - object: hand
    x: 0.05
    y: -0.75
    z: 0.12
    yaw_deg: 90
    path:
      speed: 0.15
      start_s: 0.0
      points:
        - {x: 0.05, y: -0.10, z: 0.12, wait_s: 2.0}   # over the mug: occludes it (arrives 4.33 s)
        - [0.20, -0.2525, 0.12]                       # beside the tuna can (7.76 s)
        - [0.20, -0.2525, 0.0]                        # down onto the table, fingertips touch (8.56 s)
        - {x: 0.20, y: -0.0525, z: 0.0, wait_s: 1.0}  # pushes the can 0.2 m (9.89 s)
        - [0.20, -0.0525, 0.12]
        - [0.20, -0.80, 0.12]                         # and out again
