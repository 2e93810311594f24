# Recognition among other things, several objects known and none looked for: each view's own
# evidence at every place and turn (view_search) with where its colours lie (the colour layout), and
# the pattern match's hues weighted by how rare they are around the attended place.
# An overlay of config/recognizer.yaml: the keys left out keep their defaults there.
#   roslaunch neurodyn recognizer.launch config:=$(rospack find neurodyn)/config/cluttered.yaml
#   evaluate --config config/cluttered.yaml ...
# What it gains and costs (clutter and touching objects against depth turns, a change of size and
# time per new frame): doc/evaluation.md, "The colour layout" and "The hues around the attended
# place".
dynamics:
  view_search: true
  layout_search_gain: 30.0
  layout_pattern_gain: 30.0
  layout_rotation_gain: 4.0
  hue_common_fraction: 0.02
