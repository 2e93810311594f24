# For the table-rectified view (view:=table): receptive fields of the same size on the table as the
# camera image's default ones. At the view's 2 mm a pixel and the maps' downsample of 2, 16 map px are
# 64 mm on the table; the default 24 map px are 96 mm there, against about 62 mm in the robot's camera
# image at the table's centre (f = 700 px, 0.9 m away): in the view a field around one of two
# touching objects takes in the other.
# An overlay of config/recognizer.yaml: the keys left out keep their defaults there. A memory keeps
# the fields it was taught with: teach again with this file (a memory of the other size is refused).
#   roslaunch neurodyn recognizer.launch view:=table config:=$(rospack find neurodyn)/config/table_view.yaml ...
#   evaluate --config config/table_view.yaml --seen D/seen.png ...
# What it gains: doc/table_view.md, "Figures".
histograms:
  rf_sigmas: [16.0]   # [map px]
