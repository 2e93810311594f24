# Issue 7: the demo's workspace (make demo: scripts/demo.py with config/demo.yaml). Times [s], lengths
# [m]; the objects move at 0.15 m/s, the mug and the hand that pushes it at 0.06 m/s. A person shows the robot three objects one at a time: each comes
# in from the far end of the table (x = 0.85, out of view) to the show spot S = (0.10, 0) under the
# head's initial line of sight, stays there 2 s (the demo learns it there, holding the scenario's clock
# with scenario/hold_at while it does) and is put down at its place. Then three other objects are put
# on the table. Then a hand comes in from the robot's right, pushes the mug 12 cm to the left, lifts,
# hovers over the near quarter of the mug for 1 s, and leaves. Objects stand at least 0.24 m apart (about
# 150 px; the recogniser's receptive fields are wide: sigma 48 px at 640 x 480).
#   juice  at S 5.00 .. 7.00 s, placed at 8.89 s
#   mug    at S 21.50 .. 23.50 s, placed at 26.48 s
#   book   at S 27.00 .. 29.00 s, placed at 30.89 s
#   others start at 31 .. 32 s, all placed by 37.5 s
#   hand   starts at 38.5 s, touches the mug at 47.79 s, has pushed it by 49.79 s, is over it 53.00 ..
#          54.00 s, out of view by about 60 s
# The cue times the demo holds at are in config/demo.yaml; they must agree with these.
description: three objects shown and named, put down among three others; a hand pushes the mug and passes over it
head: {look_at: [0.10, 0.0, 0.0]}
objects:
  - {object: juice_carton, name: juice, x: 0.85, y: 0.0, yaw_deg: 90,
     path: {speed: 0.15, start_s: 0.0, points: [{x: 0.10, y: 0.0, wait_s: 2.0}, [0.30, 0.20]]}}
  # Pushed: its last leg starts when the hand's fingertips touch it (47.7917 s) and runs at the
  # hand's speed, so it waits at its place from 26.4814 s for 21.3103 s.
  - {object: blue_mug, name: mug, x: 0.85, y: 0.0, yaw_deg: 0,
     path: {speed: 0.06, start_s: 9.0,
            points: [{x: 0.10, y: 0.0, wait_s: 2.0}, {x: 0.02, y: -0.16, wait_s: 21.3103}, [0.02, -0.04]]}}
  - {object: book_red, name: book, x: 0.85, y: 0.0, yaw_deg: 0,
     path: {speed: 0.15, start_s: 22.0, points: [{x: 0.10, y: 0.0, wait_s: 2.0}, [0.30, -0.20]]}}
  # the others
  - {object: dice_block, name: dice, x: 0.85, y: 0.0, yaw_deg: 20,
     path: {speed: 0.15, start_s: 31.0, points: [[0.15, 0.0], [-0.02, 0.20]]}}
  - {object: tennis_ball, name: ball, x: 0.85, y: 0.02, path: {speed: 0.15, start_s: 31.5, points: [[0.44, 0.02]]}}
  - {object: candle, x: 0.85, y: -0.36, yaw_deg: 30, path: {speed: 0.15, start_s: 32.0, points: [[0.46, -0.36]]}}
  # The hand points along its +x; yaw 90: fingers towards +y, 0.11 m ahead of its origin.
  - object: hand
    x: 0.02
    y: -0.75
    z: 0.12
    yaw_deg: 90
    path:
      speed: 0.06
      start_s: 38.5
      points:
        - [0.02, -0.3125, 0.12]                      # beside the mug (45.79 s)
        - [0.02, -0.3125, 0.0]                       # down, fingertips touch it (47.79 s)
        - {x: 0.02, y: -0.1925, z: 0.0, wait_s: 0.5} # pushes it 12 cm at 6 cm/s (49.79 s)
        - [0.02, -0.1925, 0.14]                      # lifts (52.63 s)
        - {x: 0.02, y: -0.17, z: 0.14, wait_s: 1.0}  # over the mug's near quarter (53.00 .. 54.00 s)
        - [0.02, -0.85, 0.12]                        # and out (fingertips out of view at about 60 s)
