# The scene inventory's workspace (test/ros/scene.test): the demo's table with five objects standing
# from the start. Times [s] are scenario time; lengths [m]. The book is taken away (to the far end of the
# table, out of view, at 1 m/s) and put down at its place again; then a hand comes in from the robot's
# right, pushes the mug 12 cm to the left at 8 cm/s, lifts and leaves.
#   book   leaves at 3.0 s (gone at 3.53 s), back at its place at 8.06 s
#   hand   starts at 6.0 s, touches the mug at 15.09 s, has pushed it by 16.59 s, lifted by 20.84 s
description: five objects on the demo's table; the book is taken away and put back; a hand pushes the mug
head: {look_at: [0.14, 0.0, 0.0]}
objects:
  - {object: juice_carton, name: juice, x: 0.30, y: 0.22, yaw_deg: 90}
  # pushed: its path starts when the hand's fingertips touch it (15.09375 s), at the hand's speed
  - {object: blue_mug, name: mug, x: 0.02, y: 0.16, yaw_deg: 0,
     path: {speed: 0.08, start_s: 15.09375, points: [[0.02, 0.28]]}}
  - {object: book_red, name: book, x: 0.32, y: -0.08, yaw_deg: 0,
     path: {speed: 1.0, start_s: 3.0, points: [{x: 0.85, y: -0.08, wait_s: 4.0}, [0.32, -0.08]]}}
  - {object: dice_block, name: dice, x: -0.08, y: -0.18, yaw_deg: 20}
  - {object: tennis_ball, name: ball, x: 0.15, y: -0.22}
  # The hand points along its +x; yaw 90: fingers towards +y, 0.11 m ahead of its origin.
  - object: hand
    x: 0.02
    y: -0.60
    z: 0.12
    yaw_deg: 90
    path:
      speed: 0.08
      start_s: 6.0
      points:
        - [0.02, 0.0075, 0.12]                        # beside the mug (13.59 s)
        - [0.02, 0.0075, 0.0]                         # down, fingertips touch it (15.09 s)
        - {x: 0.02, y: 0.1275, z: 0.0, wait_s: 0.5}   # pushes it 12 cm (16.59 s)
        - [0.02, 0.1275, 0.30]                        # lifts (20.84 s)
        - [0.02, -0.85, 0.30]                         # and out
