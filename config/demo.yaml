# Issue 7: the demo's script (scripts/demo.py, make demo), on scenario config/scenarios/demo.yaml.
# Cue times are the scenario's [s] (its clock is held at each cue while the robot works); they must
# agree with the timeline in the scenario's header. Deadlines are wall-clock seconds: a phase that
# misses one is reported and the demo goes on; one that cannot start (no camera, no service) ends it.
scenario: demo
# taught one at a time, each learned from the one view at the show spot, at the cue (mid-wait)
teach:
  - {name: juice, label: juice, cue_s: 6.0}
  - {name: mug, label: mug, cue_s: 15.0}
  - {name: book, label: book, cue_s: 24.0}
all_placed_s: 33.5          # every object on the table (by 30.9 s), the hand not yet in
# found in this order; the pushed one is followed through the push and the passing hand
find: [mug, juice, book]
push: {name: mug, until_s: 46.5, hand_over_s: [40.17, 41.17]}   # the hand out of view by until_s
settle_px: 4.0              # gaze settled: recognised this near the image centre ...
settle_frames: 15           # ... this many recognised frames in a row
measure_frames: 30          # the figures: means over this many frames once settled
deadline_recognise_s: 60.0
deadline_settle_s: 40.0
deadline_reach_s: 120.0
deadline_start_s: 120.0     # for the camera, the recogniser's services, tf
gif: {width: 320, every_s: 0.5, fps: 6}   # a frame of the overlay every every_s of wall time
