# The demo's script (scripts/demo.py, make demo), on scenario config/scenarios/demo.yaml.
# Cue times are the scenario's [s] (its clock is held at each cue while the robot works); they must
# agree with the timeline in the scenario's header. Deadlines are wall-clock seconds: a phase that
# misses one is reported and the demo goes on; one that cannot start (no camera, no service) ends it.
scenario: demo
# taught one at a time, each learned from the one view at the show spot, at the cue (mid-wait)
teach:
  - {name: juice, label: juice, cue_s: 6.0}
  - {name: mug, label: mug, cue_s: 19.4}
  - {name: book, label: book, cue_s: 23.5}
all_placed_s: 27.0          # every object on the table (by 26.1 s), the hand not yet in
# First the head follows the pushed one: found, followed through the push and the passing hand, then
# the head goes back to its start. Then each is found afresh from there, in this order, and grasped;
# its time runs from that find to the approach's `reached`.
find: [mug, juice, book]
push: {name: mug, until_s: 51.5, hand_over_s: [40.59, 41.59]}   # the hand out of view by until_s
# the head's speed limit for the demo (launch/demo_servo.launch; servo.yaml has 0.2): the recogniser
# follows an object moving a few pixels a frame, and a faster turn moves the picture by tens
gaze_max_velocity: [0.12, 0.12]   # [rad/s] pan, tilt
# further GazeController parameters over servo.yaml's: its gain near the centre halved (6.0 there). The
# recogniser answers some 7 frames a second, a few frames late, and its estimate of a tall object (the
# juice carton) steps by a few px as the head turns; at 6/s the head swung between its speed limits
# around the carton (5 to 23 % of its commands at the limit while it settled, 6 to 19 s after the
# carton was recognised, the longer under load), at 3/s none at the limit (4.0 to 6.7 s). Following the
# pushed mug rests on the feed-forward of its velocity and stays as close (worst 32 to 37 px at 6/s,
# 36 to 38 px at 3/s).
gaze_params: {gain_at_zero: 3.0}   # [1/s] vpAdaptiveGain lambda(0)
settle_px: 4.0              # gaze settled: recognised this near the image centre ...
settle_frames: 15           # ... this many recognised frames of the last 20
measure_frames: 30          # the figures: means over this many frames once settled
deadline_recognise_s: 60.0
deadline_settle_s: 20.0
deadline_reach_s: 90.0
# The arm reaches for the pose the recogniser gave once the head had settled (the median of its poses
# over measure_frames: position, and yaw modulo the grasp's symmetry), republished to GraspApproach:
# the arm crosses the camera's view on its way and would disturb the recognition it depends on. The head holds still while the arm moves. Between
# objects the arm goes back to its start (all joints 0, upright, out of view) and the head to its
# start (the overview of the table), with a joint-space proportional move.
home: {gain: 1.5, max_velocity: 0.8, tolerance_rad: 0.02, deadline_s: 40.0}   # [1/s], [rad/s], [rad], [s]
deadline_start_s: 120.0     # for the camera, the recogniser's services, tf, and each object's controllers
# the GIF: a 240 px wide overlay frame every every_s of wall time; frames whose mean absolute change
# from the last kept one is under min_change (of 255) are dropped; then at most max_frames, evenly
gif: {width: 240, every_s: 0.5, min_change: 1.5, max_frames: 120, colours: 64, fps: 5}
