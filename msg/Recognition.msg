# What the recogniser reads out for one image (neurodyn/Recognizer nodelet, ~recognition).
# header: the image's header (stamp and frame), so a consumer can match it to its image.
std_msgs/Header header

uint8 SEARCHING=0    # no peak in the shift or rotation field
uint8 DECIDING=1     # peaks, but no stable decision yet
uint8 RECOGNIZED=2   # a decision: label, position and angle below are the recognised object's
uint8 LOST=3         # was recognised, then no decision for more than lost_after_frames frames,
                     # or no image for image_timeout s; label, x, y, angle are the last decision's
uint8 state

string label         # the strongest memory entry's label ("" while the memory is empty)
string target        # the label looked for (~find), "" while any learned object is
float64 confidence   # its share of the pattern read-out, 0..1
float64 x            # the object's centre in the image [px]; with depth, where the estimate lay on a
float64 y            # touching neighbour and the learned heights fit beside it, the object's middle there
float64 angle        # in-plane angle relative to the learned view [rad], counter-clockwise as displayed
float64 scale        # the object's size relative to the learned view [ratio, 1 = as learned]
int32 iterations     # loop iterations since the last reset
float64[] activations  # pattern read-out weight of every memory entry (one per learned view)
string[] labels        # the label of each of those entries
