# One object of the scene inventory (neurodyn/Recognizer nodelet with ~scene true, ~objects).
uint8 TRACKED=0      # confirmed by the last visit
uint8 LOST=1         # not confirmed for lost_after s, and a revisit has missed it since; it is dropped
                     # after drop_after s unless seen again

string label
int32 instance       # 0, 1, ... among the objects of this label; tf frame neurodyn_<label>_<instance>
int32 id             # unique while the nodelet runs: the same object keeps it while it moves
uint8 state
float64 confidence   # the recogniser's confidence at the last confirmation, 0..1
float64 x            # centre in the image [px] at the last confirmation
float64 y
float64 angle        # in-plane angle relative to the learned view [rad], counter-clockwise as displayed
float64 scale        # size relative to the learned view [ratio, 1 = as learned]
bool pose_valid      # pose below is known: workspace_frame set, camera_info and tf at hand
geometry_msgs/PoseStamped pose   # on the table plane in workspace_frame (the ray of x, y hit z = table_z)
time first_seen      # the image stamp it was first listed at
time last_confirmed  # the image stamp it was last confirmed at
