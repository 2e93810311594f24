# The demo's workspace (make demo: scripts/demo.py with config/demo.yaml). Times [s], lengths
# [m]. Three other objects stand on the table from the start. A person shows the robot three objects
# one at a time: each comes in from the far end of the table (x = 0.85, out of view) to the show spot
# S = (0.10, 0) under the head's initial line of sight, stays there 2 s (the demo learns it there,
# holding the scenario's clock with scenario/hold_at while it does) and is put down at its place. Then
# a hand comes in from the robot's right, pushes the mug 12 cm to the left at 8 cm/s, lifts, hovers
# over the near quarter of the mug for 1 s, and leaves. The juice and the book move at 0.15 m/s, the
# mug and the hand at 0.08 m/s. Objects stand at least 0.2 m apart (about 130 px; the recogniser's
# receptive fields are wide: sigma 48 px at 640 x 480), and the named ones on the robot's left or
# far side, where the head looking at them does not see the arm's base.
#   juice  at S 5.00 .. 7.00 s, placed at 8.98 s
#   mug    at S 18.375 .. 20.375 s, placed at 22.61 s
#   book   at S 22.50 .. 24.50 s, placed at 26.06 s
#   hand   starts at 27.5 s, touches the mug at 36.59 s, has pushed it by 38.09 s, is over it 40.59 ..
#          41.59 s, its fingertips out of view by 51 s
# The cue times the demo holds at are in config/demo.yaml; they must agree with these.
description: three objects shown and named, put down among three others; a hand pushes the mug and passes over it
head: {look_at: [0.10, 0.0, 0.0]}
objects:
  - {object: juice_carton, name: juice, x: 0.85, y: 0.0, yaw_deg: 90,
     path: {speed: 0.15, start_s: 0.0, points: [{x: 0.10, y: 0.0, wait_s: 2.0}, [0.30, 0.22]]}}
  # Pushed: its last leg starts when the hand's fingertips touch it (36.59375 s) and runs at the
  # hand's speed, so it waits at its place from 22.611068 s for 13.982682 s.
  - {object: blue_mug, name: mug, x: 0.85, y: 0.0, yaw_deg: 0,
     path: {speed: 0.08, start_s: 9.0,
            points: [{x: 0.10, y: 0.0, wait_s: 2.0}, {x: 0.02, y: 0.16, wait_s: 13.982682}, [0.02, 0.28]]}}
  - {object: book_red, name: book, x: 0.85, y: 0.0, yaw_deg: 0,
     path: {speed: 0.15, start_s: 17.5, points: [{x: 0.10, y: 0.0, wait_s: 2.0}, [0.32, -0.08]]}}
  # the others, on the table from the start
  - {object: dice_block, name: dice, x: -0.08, y: -0.18, yaw_deg: 20}
  - {object: tennis_ball, name: ball, x: 0.15, y: -0.22}
  - {object: candle, x: 0.45, y: -0.28, yaw_deg: 30}
  # The hand points along its +x; yaw 90: fingers towards +y, 0.11 m ahead of its origin.
  - object: hand
    x: 0.02
    y: -0.60
    z: 0.12
    yaw_deg: 90
    path:
      speed: 0.08
      start_s: 27.5
      points:
        - [0.02, 0.0075, 0.12]                        # beside the mug (35.09 s)
        - [0.02, 0.0075, 0.0]                         # down, fingertips touch it (36.59 s)
        - {x: 0.02, y: 0.1275, z: 0.0, wait_s: 0.5}   # pushes it 12 cm (38.09 s)
        - [0.02, 0.1275, 0.14]                        # lifts (40.34 s)
        - {x: 0.02, y: 0.1475, z: 0.14, wait_s: 1.0}  # over the mug's near quarter (40.59 .. 41.59 s)
        - [0.02, -0.85, 0.12]                         # and out (fingertips out of view by 51 s)
