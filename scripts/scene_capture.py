#!/usr/bin/env python3
"""The scene inventory in rviz: the simulation's scene scenario (config/scenarios/scene.yaml, five
objects on the demo's table), the recogniser with scene:=true on the table view with depth; every
object is learned at its ground-truth pixel, the inventory emptied, and once every object is listed
rviz (rviz/neurodyn.rviz, under Xvfb) is captured with its labelled markers. Writes OUT/rviz_scene.png
and OUT/objects.txt (the inventory as listed).

    scripts/scene_capture.py --out DIR        (ROS_MASTER_URI: a master of its own, see scene_capture.sh)
"""
import argparse
import os
import subprocess
import sys
import time

import rospy
import tf2_ros
from geometry_msgs.msg import Point
from sensor_msgs.msg import CameraInfo
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from neurodyn.msg import SceneObjects
from neurodyn.srv import Learn, LearnRequest

NAMES = ["juice", "mug", "book", "dice", "ball"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--rviz", default=os.path.join(os.path.dirname(__file__), "..", "rviz", "neurodyn.rviz"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rospy.init_node("scene_capture")
    tf = tf2_ros.Buffer(rospy.Duration(60))
    tf2_ros.TransformListener(tf)
    state = {}
    rospy.Subscriber("/recognizer/objects", SceneObjects, lambda m: state.__setitem__("objects", m))
    hold = rospy.Publisher("/scenario/hold_at", Float64, queue_size=1, latch=True)
    hold.publish(Float64(0.0))
    info = rospy.wait_for_message("/camera/camera_info", CameraInfo, timeout=60)
    rospy.wait_for_service("/recognizer/learn", timeout=60)
    learn = rospy.ServiceProxy("/recognizer/learn", Learn)
    for n in NAMES:
        t = tf.lookup_transform(info.header.frame_id, "gt/" + n, rospy.Time(0), rospy.Duration(20)).transform.translation
        u = info.K[0] * t.x / t.z + info.K[2]
        v = info.K[4] * t.y / t.z + info.K[5]
        for _ in range(100):
            r = learn(LearnRequest(label=n, use_point=True, point=Point(u, v, 0)))
            if r.success or "no image received yet" not in r.message:
                break
            time.sleep(0.2)
        print(f"learned {n} at ({u:.1f}, {v:.1f}) px: {r.message}")
    rospy.ServiceProxy("/recognizer/reset", Trigger)()
    deadline = time.time() + 120
    while time.time() < deadline:
        m = state.get("objects")
        if m and {o.label for o in m.objects if o.state == 0} >= set(NAMES):
            break
        time.sleep(0.2)
    display = next(f":{n}" for n in range(150, 199) if not os.path.exists(f"/tmp/.X11-unix/X{n}"))
    xvfb = subprocess.Popen(["Xvfb", display, "-screen", "0", "1500x1000x24", "-nolisten", "tcp"])
    env = dict(os.environ, DISPLAY=display, LIBGL_ALWAYS_SOFTWARE="1")
    time.sleep(2)
    rviz = subprocess.Popen(["rviz", "-d", a.rviz], env=env, stdout=open(os.path.join(a.out, "rviz.log"), "w"),
                            stderr=subprocess.STDOUT)
    time.sleep(25)  # rviz loads the robot and draws the markers (software rendering)
    png = os.path.join(a.out, "rviz_scene.png")
    subprocess.run(["import", "-window", "root", png], env=env, check=False)
    with open(os.path.join(a.out, "objects.txt"), "w") as f:
        for o in state["objects"].objects:
            line = (f"{o.label} #{o.instance} id {o.id} {'TRACKED' if o.state == 0 else 'LOST'} "
                    f"confidence {o.confidence:.2f} ({o.x:.1f}, {o.y:.1f}) px "
                    f"pose ({o.pose.pose.position.x:.3f}, {o.pose.pose.position.y:.3f}) m")
            print(line)
            f.write(line + "\n")
    rviz.terminate()
    xvfb.terminate()
    print(f"wrote {png}")


if __name__ == "__main__":
    sys.exit(main())
