# The scene inventory: every learned object in view, each with its pose (~objects). An empty array is an
# empty scene (nothing learned, or nothing learned in view).
# header: the stamp and frame of the image the inventory was last updated on.
std_msgs/Header header
SceneObject[] objects
