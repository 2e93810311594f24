#!/usr/bin/python3
"""Publishes the calibration (config/calibration.yaml, written by `rosrun neurodyn calibrate`) as a
static tf2 transform parent_frame -> child_frame (workspace -> base_link): where the robot stands in the
table's frame. launch/calibration.launch runs it; a file that is missing or malformed is a clear error
and a non-zero exit (the launch file marks the node required, so nothing runs on a robot of unknown
place).

    rosrun neurodyn publish_calibration.py _file:=config/calibration.yaml

Private parameter: ~file (the YAML: parent_frame, child_frame, translation [m] as [x, y, z],
rotation_xyzw as [x, y, z, w]; other keys are ignored)."""
import math
import sys

import rospy
import tf2_ros
import yaml
from geometry_msgs.msg import TransformStamped


def load(path):
    """The transform of the file, or a ValueError naming the file and the fault."""
    try:
        with open(path) as f:
            doc = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise ValueError("%s: %s" % (path, e))
    if not isinstance(doc, dict):
        raise ValueError("%s: not a YAML map" % path)

    def numbers(key, n):
        v = doc.get(key)
        if not isinstance(v, list) or len(v) != n:
            raise ValueError("%s: '%s' must be a list of %d numbers" % (path, key, n))
        try:
            v = [float(x) for x in v]
        except (TypeError, ValueError):
            raise ValueError("%s: '%s' must be a list of %d numbers" % (path, key, n))
        if not all(math.isfinite(x) for x in v):
            raise ValueError("%s: '%s' is not finite" % (path, key))
        return v

    t = TransformStamped()
    t.header.frame_id = str(doc.get("parent_frame", "workspace"))
    t.child_frame_id = str(doc.get("child_frame", "base_link"))
    x, y, z = numbers("translation", 3)
    qx, qy, qz, qw = numbers("rotation_xyzw", 4)
    norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if abs(norm - 1.0) > 1e-3:
        raise ValueError("%s: rotation_xyzw has norm %g, not 1" % (path, norm))
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = x, y, z
    (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
     t.transform.rotation.w) = (qx / norm, qy / norm, qz / norm, qw / norm)
    return t


def main():
    rospy.init_node("calibration_publisher")
    path = rospy.get_param("~file", "")
    try:
        if not path:
            raise ValueError("no ~file parameter (the calibration YAML)")
        t = load(path)
    except ValueError as e:
        rospy.logfatal("publish_calibration: %s", e)
        sys.exit(1)
    t.header.stamp = rospy.Time.now()
    broadcaster = tf2_ros.StaticTransformBroadcaster()
    broadcaster.sendTransform(t)
    tr, q = t.transform.translation, t.transform.rotation
    rospy.loginfo("publish_calibration: %s -> %s from %s: [%.5f %.5f %.5f] m, xyzw [%.6f %.6f %.6f %.6f]",
                  t.header.frame_id, t.child_frame_id, path, tr.x, tr.y, tr.z, q.x, q.y, q.z, q.w)
    rospy.spin()


if __name__ == "__main__":
    main()
