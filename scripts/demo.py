#!/usr/bin/env python3
"""The closed-loop demo, run by `make demo` through scripts/demo.sh beside launch/demo.launch.

A person shows the robot three objects one at a time and names each; the demo teaches the recogniser
each from that one view, at the object's ground-truth pixel (as a person clicking it in rviz would).
Then the objects are on the table among others; for each named object in turn the robot finds it
(/recognizer/find), turns its head to it (GazeController), follows it while a hand pushes it and
passes over it (the first one), and brings the arm to its pre-grasp pose (GraspApproach). Every wait
is a condition with a deadline; the scenario's clock is held at each cue (synthetic camera,
scenario/hold_at) while the robot works, so the scene waits for the robot, not the other way round.

Writes to OUT: summary.md and summary.json (per object: recognised, pose error, gaze error, grasp-
approach error, time), rviz captures (rviz_*.png), demo.gif (the recogniser's overlay), and the
progress on stdout. Exit 0 when it ran to its summary, whatever the figures; non-zero when it
cannot run (no camera, a service missing, a learn refused).

    scripts/demo.py --out DIR [--config config/demo.yaml] [--rviz rviz/neurodyn.rviz] [--no-rviz]
"""
import argparse
import copy
import io
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import rospkg
import rospy
import tf2_ros
import yaml
from geometry_msgs.msg import PoseArray, PoseStamped
from PIL import Image as PilImage
from sensor_msgs.msg import CameraInfo, CompressedImage, Image
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, String
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

from neurodyn.msg import Recognition
from neurodyn.srv import Learn, LearnRequest

try:  # /recognizer/find (srv/Find.srv): recognition restricted to one label's views
    from neurodyn.srv import Find, FindRequest
except ImportError:
    Find = None

T0 = time.monotonic()


class DemoError(RuntimeError):
    """The demo cannot go on (not a missed figure)."""


def fmt(v, spec=".1f"):
    return "-" if v is None else format(v, spec)


def log(msg, scen=None):
    s = "" if scen is None else f" | scenario {scen:6.2f} s"
    print(f"[demo {time.monotonic() - T0:6.1f} s{s}] {msg}", flush=True)


# --- small geometry (numpy) --------------------------------------------------------------------
def quat_to_rot(q):
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def rot_to_quat(r):
    w = math.sqrt(max(0.0, 1 + r[0, 0] + r[1, 1] + r[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + r[0, 0] - r[1, 1] - r[2, 2])) / 2, r[2, 1] - r[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1 - r[0, 0] + r[1, 1] - r[2, 2])) / 2, r[0, 2] - r[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1 - r[0, 0] - r[1, 1] + r[2, 2])) / 2, r[1, 0] - r[0, 1])
    return x, y, z, w


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def rot_angle(r):
    return math.acos(max(-1.0, min(1.0, (np.trace(r) - 1) / 2)))


def wrap(a):
    return math.remainder(a, 2 * math.pi)


def wrap_symmetric(a, n):
    """An angle difference for an object alike turned by 2 pi / n (n = 0: by any angle; 1: none)."""
    if n == 0:
        return 0.0
    return math.remainder(a, 2 * math.pi / max(1, n))


def yaw_of(r):
    return math.atan2(r[1, 0], r[0, 0])


def tf_to_rt(t):
    tr, q = t.transform.translation, t.transform.rotation
    return quat_to_rot((q.x, q.y, q.z, q.w)), np.array([tr.x, tr.y, tr.z])


# --- the scene as rviz markers (the ground truth, from the catalogue's shapes) --------------------
def marker_shapes(catalogue, scenario):
    by_name = {o["name"]: o for o in catalogue["objects"]}
    shapes = []
    for o in scenario["objects"]:
        spec = by_name.get(o["object"])
        name = o.get("name", o["object"])
        if o["object"] == "hand" or spec is None:
            shapes.append((name, Marker.CUBE, (0.20, 0.08, 0.03), 0.015, False, (0.85, 0.65, 0.55)))
            continue
        size, shape, side = spec["size"], spec["shape"], spec.get("rest", "upright") == "side"
        colour = tuple(c / 255.0 for c in spec["colour"])
        if shape == "box":
            dims = (size[2], size[0], size[1]) if side else tuple(size)
            shapes.append((name, Marker.CUBE, dims, dims[2] / 2, False, colour))
        elif shape == "ball":
            shapes.append((name, Marker.SPHERE, (size[0],) * 3, size[0] / 2, False, colour))
        else:  # cylinder, bottle, mug, cone: a cylinder of diameter size[0], length size[1]
            d, l = size[0], size[1]
            shapes.append((name, Marker.CYLINDER, (d, d, l), d / 2 if side else l / 2, side, colour))
    return shapes


class Demo:
    def __init__(self, args):
        self.args = args
        share = rospkg.RosPack().get_path("neurodyn")
        self.share = share
        with open(args.config) as f:
            self.cfg = yaml.safe_load(f)
        scen = self.cfg["scenario"]
        scen_path = scen if "/" in scen else os.path.join(share, "config", "scenarios", scen + ".yaml")
        with open(scen_path) as f:
            self.scenario = yaml.safe_load(f)
        with open(os.path.join(share, "config", "objects.yaml")) as f:
            self.catalogue = yaml.safe_load(f)
        self.names = [o.get("name", o["object"]) for o in self.scenario["objects"]]
        self.shapes = marker_shapes(self.catalogue, self.scenario)
        self.out = args.out
        os.makedirs(self.out, exist_ok=True)
        self.lock = threading.Lock()
        self.scen_t = None
        self.info = None
        self.ids = None          # (stamp, frame index, uint16 array)
        self.frames = 0
        self.recs = []           # (frame index, Recognition)
        self.poses = []          # PoseStamped from the recogniser
        self.gt = None
        self.grasp_state = ""
        self.gaze_state = ""
        self.grasp_target = None
        self.grasp_phases = None
        self.grasp_t0 = T0
        self.gif_frames = []
        self.last_gif = 0.0
        self.last_small = 0.0
        self.children = []
        self.captures, self.overlays = [], []
        self.seen = {}  # name -> the recogniser's PoseStamped the arm reaches for
        self.arm_q = None
        self.head_q = self.head_q0 = None
        self.results = {}
        self.events = []

    # --- ROS plumbing ------------------------------------------------------------------------
    def start_ros(self):
        rospy.init_node("demo", disable_signals=True)
        self.tf = tf2_ros.Buffer(rospy.Duration(120))
        self.tf_listener = tf2_ros.TransformListener(self.tf)
        self.hold_pub = rospy.Publisher("/scenario/hold_at", Float64, queue_size=1, latch=True)
        self.small_pub = rospy.Publisher("/demo/overlay/compressed", CompressedImage, queue_size=2)
        self.marker_pub = rospy.Publisher("/demo/scene_markers", MarkerArray, queue_size=1)
        rospy.Subscriber("/scenario/time", Float64, self.on_time, queue_size=10)
        rospy.Subscriber("/camera/camera_info", CameraInfo, self.on_info, queue_size=10)
        self.ids_sub = None  # subscribed only while ground-truth pixels are wanted (it costs a render pass)
        rospy.Subscriber("/recognizer/recognition", Recognition, self.on_rec, queue_size=50)
        rospy.Subscriber("/recognizer/object_pose", PoseStamped, self.on_pose, queue_size=50)
        rospy.Subscriber("/recognizer/debug/overlay", Image, self.on_overlay, queue_size=2, buff_size=2 ** 22)
        rospy.Subscriber("/gt/poses", PoseArray, self.on_gt, queue_size=10)
        rospy.Subscriber("/joint_states", JointState, self.on_joints, queue_size=10)
        self.arm_pub = rospy.Publisher("/arm/joint_velocity", Float64MultiArray, queue_size=10)
        self.head_pub = rospy.Publisher("/head/joint_velocity", Float64MultiArray, queue_size=10)
        self.seen_pub = rospy.Publisher("/demo/grasp_object_pose", PoseStamped, queue_size=10)
        rospy.Subscriber("/grasp_approach/state", String, self.on_grasp_state, queue_size=10)
        rospy.Subscriber("/gaze_controller/state", String, self.on_gaze_state, queue_size=10)
        rospy.Subscriber("/grasp_approach/grasp_target", PoseStamped, self.on_grasp_target, queue_size=10)

    def symmetry(self, name):
        """The object's turn symmetry for its pose figures: the catalogue's optional `symmetry`, else its
        shape's (as the catalogue's header and render_dataset have it): a ball or an upright can, bottle
        or cone any turn (0); a box half a turn (2; a quarter with equal horizontal sides), a lying can
        half a turn; a lying bottle or cone, a mug (its handle) none (1)."""
        kind = next((o["object"] for o in self.scenario["objects"] if o.get("name", o["object"]) == name), name)
        spec = next((o for o in self.catalogue["objects"] if o["name"] == kind), {})
        if "symmetry" in spec:
            return int(spec["symmetry"])
        shape, side, size = spec.get("shape"), spec.get("rest", "upright") == "side", spec.get("size", [])
        if shape == "ball" or (shape in ("cylinder", "bottle", "cone") and not side):
            return 0
        if shape == "box" and len(size) == 3:
            a, b = size[0], size[2] if side else size[1]
            return 4 if abs(a - b) < 1e-6 else 2
        if shape == "cylinder":
            return 2
        return 1

    def want_ids(self, on):
        if on and self.ids_sub is None:
            with self.lock:
                self.ids = None
            self.ids_sub = rospy.Subscriber("/camera/object_ids", Image, self.on_ids, queue_size=2, buff_size=2 ** 22)
            self.wait(lambda: self.ids is not None, 30, "camera/object_ids", fatal=True)
        elif not on and self.ids_sub is not None:
            self.ids_sub.unregister()
            self.ids_sub = None

    def on_joints(self, m):
        self.arm_q = [p for n, p in zip(m.name, m.position) if n.startswith("arm_joint_")]
        head = dict(zip(m.name, m.position))
        self.head_q = [head.get("head_pan_joint"), head.get("head_tilt_joint")]
        if self.head_q0 is None and None not in self.head_q:
            self.head_q0 = list(self.head_q)

    def on_time(self, m):
        self.scen_t = m.data

    def on_info(self, m):
        self.info = m
        with self.lock:
            self.frames += 1

    def on_ids(self, m):
        a = np.frombuffer(m.data, dtype="<u2").reshape(m.height, m.width)
        with self.lock:
            self.ids = (m.header.stamp, self.frames, a)

    def on_rec(self, m):
        with self.lock:
            self.recs.append((self.frames, m))

    def on_pose(self, m):
        with self.lock:
            self.poses.append(m)

    def on_gt(self, m):
        self.gt = m
        now = time.monotonic()
        if now - getattr(self, "last_markers", 0) > 0.5:
            self.last_markers = now
            self.publish_markers(m)

    def on_grasp_state(self, m):
        now = time.monotonic()
        self.grasp_state = m.data
        self.events.append((now - T0, self.scen_t, "grasp_approach: " + m.data))
        phases = getattr(self, "grasp_phases", None)
        key = m.data.split(" (")[0]  # the approach's phase, without a reason in brackets
        if phases is not None and key in ("approaching", "approaching: second look", "approaching: final descent",
                                          "reached") and key not in phases:
            phases[key] = now - self.grasp_t0

    def on_gaze_state(self, m):
        self.gaze_state = m.data

    def on_grasp_target(self, m):
        self.grasp_target = m

    def on_overlay(self, m):
        self.overlay = m
        now = time.monotonic()
        gif = self.cfg["gif"]
        want_gif = now - self.last_gif >= gif["every_s"]
        want_small = now - self.last_small >= 0.2  # 5 Hz into the bag
        if not (want_gif or want_small) or m.encoding not in ("bgr8", "rgb8"):
            return
        a = np.frombuffer(m.data, dtype=np.uint8).reshape(m.height, m.width, 3)
        if m.encoding == "bgr8":
            a = a[:, :, ::-1]
        w = gif["width"]
        img = PilImage.fromarray(np.ascontiguousarray(a)).resize((w, w * m.height // m.width), PilImage.BILINEAR)
        if want_small:
            self.last_small = now
            buf = io.BytesIO()
            img.save(buf, format="JPEG", quality=70)
            c = CompressedImage()
            c.header = m.header
            c.format = "jpeg"
            c.data = buf.getvalue()
            self.small_pub.publish(c)
        if want_gif:
            self.last_gif = now
            self.gif_frames.append(img)

    def publish_markers(self, gt):
        arr = MarkerArray()
        table = Marker()
        table.header.frame_id = gt.header.frame_id
        table.ns, table.id, table.type = "table", 0, Marker.CUBE
        table.pose.position.x, table.pose.position.z = 0.1, -0.01
        table.pose.orientation.w = 1.0
        table.scale.x, table.scale.y, table.scale.z = 0.9, 0.9, 0.02
        table.color.r, table.color.g, table.color.b, table.color.a = 0.82, 0.70, 0.52, 1.0
        arr.markers.append(table)
        for i, (pose, (name, kind, dims, zc, side, colour)) in enumerate(zip(gt.poses, self.shapes)):
            mk = Marker()
            mk.header.frame_id = gt.header.frame_id
            mk.ns, mk.id, mk.type = "scene", i, kind
            q = pose.orientation
            r = quat_to_rot((q.x, q.y, q.z, q.w))
            if side and kind == Marker.CYLINDER:  # its axis along the pose's x
                r = r @ np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0.0]])
            p = np.array([pose.position.x, pose.position.y, pose.position.z]) + r[:, 2] * 0 + np.array([0, 0, zc])
            mk.pose.position.x, mk.pose.position.y, mk.pose.position.z = p
            (mk.pose.orientation.x, mk.pose.orientation.y, mk.pose.orientation.z,
             mk.pose.orientation.w) = rot_to_quat(r)
            mk.scale.x, mk.scale.y, mk.scale.z = dims
            mk.color.r, mk.color.g, mk.color.b = colour
            mk.color.a = 1.0
            arr.markers.append(mk)
        try:
            self.marker_pub.publish(arr)
        except rospy.ROSException:
            pass  # shutting down: the topic is closed while a last ground-truth message comes in

    # --- waiting ----------------------------------------------------------------------------
    def wait(self, pred, deadline_s, what, fatal=False):
        end = time.monotonic() + deadline_s
        while time.monotonic() < end and not rospy.is_shutdown():
            if pred():
                return True
            time.sleep(0.01)
        if pred():
            return True
        if fatal:
            raise DemoError(f"{what}: not within {deadline_s:.0f} s")
        log(f"MISSED: {what} not within {deadline_s:.0f} s", self.scen_t)
        return False

    def hold(self, t):
        self.hold_pub.publish(Float64(t))

    def run_scenario_to(self, t, deadline_s=120.0):
        """Lets the scenario's clock run to t and hold there."""
        self.hold(t)
        self.wait(lambda: self.scen_t is not None and self.scen_t >= t - 1e-6, deadline_s,
                  f"the scenario reaching {t:.2f} s", fatal=True)

    def frames_pass(self, n, deadline_s=30.0):
        f0 = self.frames
        self.wait(lambda: self.frames >= f0 + n, deadline_s, f"{n} camera frames", fatal=True)

    def spawn(self, cmd, name):
        logf = open(os.path.join(self.out, name + ".log"), "w")
        p = subprocess.Popen(cmd, stdout=logf, stderr=subprocess.STDOUT, start_new_session=True)
        self.children.append(p)
        return p

    def stop(self, p):
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGINT)
            try:
                p.wait(15)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()

    # --- ground truth ---------------------------------------------------------------------------
    def next_gt_offset(self, name, last_f, cx, cy):
        """Waits a moment; on a new id-mask frame, the object's ground-truth pixel distance from
        (cx, cy). Returns (the frame seen, the distance or None)."""
        time.sleep(0.005)
        with self.lock:
            f = self.ids[1] if self.ids else -1
        if f == last_f:
            return last_f, None
        p = self.gt_pixel(name)
        return f, (math.hypot(p[0] - cx, p[1] - cy) if p else None)

    def gt_pixel(self, name):
        """The object's visible pixels' centroid in the latest id image (None if none are seen)."""
        with self.lock:
            ids = self.ids
        if ids is None:
            return None
        idx = self.names.index(name) + 1
        ys, xs = np.nonzero(ids[2] == idx)
        if len(xs) < 20:
            return None
        return float(xs.mean()), float(ys.mean()), ids[0]

    def centre(self):
        return (self.info.width - 1) / 2.0, (self.info.height - 1) / 2.0

    def lookup(self, target, source, stamp=rospy.Time(0)):
        try:
            return tf_to_rt(self.tf.lookup_transform(target, source, stamp, rospy.Duration(0.5)))
        except tf2_ros.TransformException:
            return tf_to_rt(self.tf.lookup_transform(target, source, rospy.Time(0), rospy.Duration(0.5)))

    def pixel_on_table(self, u, v, stamp):
        """The workspace point on z = 0 seen at pixel (u, v) (pinhole from camera_info; D is zero)."""
        k = self.info.K
        r, o = self.lookup("workspace", self.info.header.frame_id, stamp)
        d = r @ np.array([(u - k[2]) / k[0], (v - k[5]) / k[4], 1.0])
        return o + d * (-o[2] / d[2])

    # --- the phases -------------------------------------------------------------------------------
    def start(self):
        dl = self.cfg["deadline_start_s"]
        log("waiting for the synthetic camera, the recogniser, tf")
        self.wait(lambda: self.info is not None and self.scen_t is not None, dl, "camera_info and scenario/time",
                  fatal=True)
        for s in ("/recognizer/learn", "/recognizer/reset"):
            try:
                rospy.wait_for_service(s, dl)
            except rospy.ROSException:
                raise DemoError(f"no service {s}")
        self.have_find = False
        if Find is not None:
            try:
                rospy.wait_for_service("/recognizer/find", 5.0)
                self.have_find = True
            except rospy.ROSException:
                pass
        if not self.have_find:
            log("NOTE: no /recognizer/find; finding falls back to /recognizer/reset (whichever object wins)")
        self.want_ids(True)
        self.want_ids(False)
        self.wait(lambda: self.tf.can_transform("workspace", self.info.header.frame_id, rospy.Time(0)), dl,
                  "tf workspace -> camera", fatal=True)
        self.view = rospy.get_param("/recognizer/view", "camera")
        self.depth = rospy.get_param("/recognizer/depth", False)
        self.learn = rospy.ServiceProxy("/recognizer/learn", Learn)
        self.reset = rospy.ServiceProxy("/recognizer/reset", Trigger)
        self.find = rospy.ServiceProxy("/recognizer/find", Find) if self.have_find else None
        log(f"up: camera {self.info.width}x{self.info.height}, scenario {self.cfg['scenario']}, "
            f"{len(self.names)} objects; recogniser's view {self.view}, depth {self.depth}; held at {self.scen_t:.2f} s")

    def teach(self):
        for item in self.cfg["teach"]:
            name, label, cue = item["name"], item["label"], item["cue_s"]
            self.run_scenario_to(cue)
            self.want_ids(True)
            self.frames_pass(5)  # the recogniser has an image of the held scene
            px = self.gt_pixel(name)
            self.want_ids(False)
            if px is None:
                raise DemoError(f"{name} is not in view at the show spot")
            u, v, stamp = px
            # the recogniser's yaw convention: the table direction of the learned view's x axis (in the
            # camera view the image's x axis carried onto the table; in the table view its right, which
            # is the up frame's x axis turned clockwise)
            if self.view == "table":
                up_frame = rospy.get_param("/recognizer/table_view/up_frame", "base_link")
                if up_frame:
                    r_up, _ = self.lookup("workspace", up_frame)
                    up_yaw = yaw_of(r_up)
                else:  # the camera's heading: its optical axis on the table
                    r_c, _ = self.lookup("workspace", self.info.header.frame_id, stamp)
                    up_yaw = math.atan2(r_c[1, 2], r_c[0, 2])
                yaw_image_x = up_yaw - math.pi / 2
            else:
                a, b = self.pixel_on_table(u, v, stamp), self.pixel_on_table(u + 20.0, v, stamp)
                yaw_image_x = math.atan2(b[1] - a[1], b[0] - a[0])
            r_gt, _ = self.lookup("workspace", "gt/" + name, stamp)
            req = LearnRequest(label=label, use_point=True)
            req.point.x, req.point.y = u, v
            res = self.learn(req)
            if not res.success:
                raise DemoError(f"learning {label} refused: {res.message}")
            self.results[name] = {"label": label, "learned_px": [u, v],
                                  "yaw_offset": wrap(yaw_image_x - yaw_of(r_gt)),
                                  "symmetry": self.symmetry(name), "learned": res.message}
            log(f"taught '{label}': shown at ({u:.1f}, {v:.1f}) px, learned from this one view ({res.message})",
                self.scen_t)
            if item is self.cfg["teach"][0]:
                self.frames_pass(20)
                self.capture("rviz_1_teach")
        log("putting the objects on the table among the others")
        self.run_scenario_to(self.cfg["all_placed_s"])
        self.frames_pass(10)
        self.capture("rviz_2_table")

    def recognised_now(self, label, since):
        with self.lock:
            r = [m for f, m in self.recs[since:]]
        if not r:
            return False
        m = r[-1]  # after a find, only a decision that looked for this label counts
        return m.state == Recognition.RECOGNIZED and m.label == label and \
            (not self.have_find or getattr(m, "target", label) == label)

    def settle(self, label, deadline_s):
        """Waits until settle_frames of the last settle_frames * 4 / 3 frames were recognised within
        settle_px of the centre (a stray frame or two does not start the count again)."""
        cx, cy = self.centre()
        need, tol = self.cfg["settle_frames"], self.cfg["settle_px"]
        window = need + max(1, need // 3)
        state = {"i": len(self.recs), "last": []}

        def pred():
            with self.lock:
                new = self.recs[state["i"]:]
                state["i"] = len(self.recs)
            for _, m in new:
                ok = m.state == Recognition.RECOGNIZED and m.label == label and \
                    math.hypot(m.x - cx, m.y - cy) < tol
                state["last"] = (state["last"] + [ok])[-window:]
            return sum(state["last"]) >= need
        return self.wait(pred, deadline_s, f"the head settling on '{label}' (within {tol:.0f} px)")

    def measure(self, name, label):
        """Gaze (ground-truth pixel off the centre) and pose (object_pose vs gt/<name>) over frames."""
        cx, cy = self.centre()
        n = self.cfg["measure_frames"]
        self.want_ids(True)
        gaze, est, pos, ang = [], [], [], []
        i_pose, i_rec, last_f = len(self.poses), len(self.recs), -1
        end = time.monotonic() + 30
        while len(gaze) < n and time.monotonic() < end:
            last_f, d = self.next_gt_offset(name, last_f, cx, cy)
            if d is not None:
                gaze.append(d)
        self.want_ids(False)
        with self.lock:
            poses = self.poses[i_pose:]
            recs = [m for _, m in self.recs[i_rec:]]
        for m in recs:
            if m.state == Recognition.RECOGNIZED and m.label == label:
                est.append(math.hypot(m.x - cx, m.y - cy))
        for ps in poses:
            try:
                r_gt, t_gt = self.lookup("workspace", "gt/" + name, ps.header.stamp)
            except tf2_ros.TransformException:
                continue
            q = ps.pose.orientation
            yaw = yaw_of(quat_to_rot((q.x, q.y, q.z, q.w)))
            pos.append(math.hypot(ps.pose.position.x - t_gt[0], ps.pose.position.y - t_gt[1]))
            ang.append(abs(wrap_symmetric(yaw - (yaw_of(r_gt) + self.results[name]["yaw_offset"]),
                                          self.results[name]["symmetry"])))
        out = {"gaze_px": float(np.mean(gaze)) if gaze else None,
               "gaze_px_worst": float(np.max(gaze)) if gaze else None,
               "estimate_off_centre_px": float(np.mean(est)) if est else None,
               "pose_mm": 1000 * float(np.median(pos)) if pos else None,
               "pose_deg": math.degrees(float(np.median(ang))) if ang else None,
               "pose_samples": len(pos)}
        # The pose the arm will reach for: the median of these poses, its position and its yaw (the yaws
        # taken modulo the grasp's symmetry about the sample nearest the median position).
        mine = [ps for ps in poses if ps.header.frame_id == "workspace"]
        if mine:
            xy = np.array([[ps.pose.position.x, ps.pose.position.y] for ps in mine])
            med = np.median(xy, axis=0)
            ref = copy.deepcopy(mine[int(np.argmin(np.linalg.norm(xy - med, axis=1)))])
            q = ref.pose.orientation
            r_ref = quat_to_rot((q.x, q.y, q.z, q.w))
            order = self.grasp_order(name)
            turn = 0.0
            if order != 0:
                yaw_ref = yaw_of(r_ref)
                turn = float(np.median([wrap_symmetric(yaw_of(quat_to_rot((p.pose.orientation.x, p.pose.orientation.y,
                                                                             p.pose.orientation.z, p.pose.orientation.w)))
                                                       - yaw_ref, order) for p in mine]))
            ref.pose.position.x, ref.pose.position.y = float(med[0]), float(med[1])
            (ref.pose.orientation.x, ref.pose.orientation.y, ref.pose.orientation.z,
             ref.pose.orientation.w) = rot_to_quat(rot_z(turn) @ r_ref)
            self.seen[name] = ref
            out["reach_for_samples"] = len(mine)
        return out

    def grasp_order(self, name):
        """The order of the grasp's turn symmetry: the object's (grasp_symmetry), with a two-finger
        gripper's half turn (0: any angle)."""
        n = self.grasp_symmetry(name)
        two_finger = rospy.get_param("/grasp_approach/symmetric_gripper", True)
        return n * 2 // math.gcd(n, 2) if (two_finger and n > 0) else n

    def follow_push(self, name, label, res):
        """Lets the hand push the object and pass over it; the head must keep it in view. Figures into res."""
        push = self.cfg["push"]
        cx, cy = self.centre()
        i_rec = len(self.recs)
        worst, worst_t, others, last_f = 0.0, None, set(), -1
        hover = push["hand_over_s"]
        self.want_ids(True)
        self.hold(push["until_s"])
        t_push = time.monotonic()
        log(f"a hand pushes '{label}' and passes over it", self.scen_t)
        captured = False
        end = time.monotonic() + 120
        while (self.scen_t or 0) < push["until_s"] - 1e-6 and time.monotonic() < end:
            last_f, d = self.next_gt_offset(name, last_f, cx, cy)
            if d is not None and d > worst:
                worst, worst_t = d, self.scen_t
            if not captured and self.scen_t is not None and self.scen_t >= (hover[0] + hover[1]) / 2:
                captured = True
                self.hold(self.scen_t)  # hold the hand over the object for the capture
                self.capture("rviz_4_hand")
                self.hold(push["until_s"])
        self.want_ids(False)
        with self.lock:
            recs = [m for _, m in self.recs[i_rec:]]
        for m in recs:
            if m.state == Recognition.RECOGNIZED and m.label != label:
                others.add(m.label)
        res["push_wall_s"] = time.monotonic() - t_push
        res["push_worst_px"] = worst
        res["push_worst_at_s"] = worst_t
        res["push_other_labels"] = sorted(others)
        res["push_lost_frames"] = sum(1 for m in recs if m.state != Recognition.RECOGNIZED)
        res["push_frames"] = len(recs)
        log(f"followed: worst {worst:.1f} px off the centre (at {worst_t or 0:.2f} s), other labels reported: "
            f"{sorted(others) or 'none'}, {res['push_lost_frames']} of {len(recs)} frames not recognised", self.scen_t)

    def grasp_symmetry(self, name):
        """The object's turn symmetry order for the grasp, from the catalogue's shape: a lying box, can or
        bottle looks alike turned by half a circle (2), an upright can, a mug (its body) or a ball at any
        angle (0), anything else not at all (1)."""
        obj = next((o for o in self.scenario["objects"] if o.get("name", o["object"]) == name), None)
        spec = next((c for c in self.catalogue["objects"] if obj and c["name"] == obj["object"]), None)
        if spec is None:
            return 1
        shape, side = spec["shape"], spec.get("rest", "upright") == "side"
        if shape == "ball" or shape == "mug" or (shape in ("cylinder", "bottle") and not side):
            return 0
        if shape in ("box", "cylinder", "bottle"):
            return 2
        return 1

    def grasp_cmd(self, name):
        return self.servo_launch("gaze:=false", "manager:=grasp_manager", "object_pose:=/demo/grasp_object_pose",
                                 "require_recognition:=false", f"symmetry:={self.grasp_symmetry(name)}")

    def grasp(self, name, label, deadline_s, p, t_find):
        """Hands GraspApproach (p, running and idle) the pose to reach for and waits for its last state.
        res["time_s"]: from the find (t_find, monotonic) to the state `reached` coming in."""
        self.grasp_target = None
        self.grasp_t0 = t_find
        self.grasp_phases = {}
        seen = self.seen.get(name)
        if seen is None:
            log(f"MISSED: no pose of '{label}' to reach for")
            self.stop(p)
            return False
        done = threading.Event()

        def republish():  # the seen pose, fresh for GraspApproach's max_age
            while not done.is_set() and not rospy.is_shutdown():
                seen.header.stamp = rospy.Time.now()
                self.seen_pub.publish(seen)
                time.sleep(0.1)
        th = threading.Thread(target=republish, daemon=True)
        th.start()
        symmetry = self.grasp_symmetry(name)
        # The approach ends reached, refused (unreachable), or aborted for good (a timeout, the second
        # look refusing a target that moved, a command refused at the table); a timeout aborts until a
        # restart, and on this shared machine an approach can take longer, so the demo restarts it then,
        # within its own deadline.
        final = ("reached", "unreachable", "aborted: timeout", "aborted: target moved", "aborted: no second look",
                 "aborted: the command", "aborted: error")
        end = time.monotonic() + deadline_s
        ok, tries = False, 0
        while not ok and time.monotonic() < end:
            tries += 1
            if tries > 1:
                self.grasp_state = ""
                p = self.spawn(self.grasp_cmd(name), f"grasp_{name}_{tries}")
            ok = self.wait(lambda: self.grasp_state.startswith(final), max(1.0, end - time.monotonic()),
                           f"the arm reaching the pre-grasp pose of '{label}'")
            ok = ok and self.grasp_state.startswith("reached")
            if not ok and self.grasp_state.startswith("aborted: timeout") and time.monotonic() < end:
                log(f"GraspApproach says '{self.grasp_state}'; restarting it", self.scen_t)
                self.stop(p)
            elif not ok:
                log(f"GraspApproach says '{self.grasp_state}'", self.scen_t)
                break
        res = self.results[name]
        res["grasp_tries"] = tries
        res["approach_s"] = dict(self.grasp_phases)
        res["time_s"] = self.grasp_phases.get("reached", time.monotonic() - t_find)
        self.frames_pass(3)
        res["grasp_state"] = self.grasp_state
        res["grasp_symmetry"] = symmetry
        # The chosen grasp relative to the pose the arm reached for (E), carried onto the ground truth:
        # the truth's yaw in the recogniser's convention (+ yaw_offset), taken modulo the grasp's
        # symmetry nearest E's (any angle: E's own).
        r_g, t_g = self.lookup("workspace", "gripper_frame")
        r_o, t_o = self.lookup("workspace", "gt/" + name)
        q = seen.pose.orientation
        r_e = quat_to_rot((q.x, q.y, q.z, q.w))
        t_e = np.array([seen.pose.position.x, seen.pose.position.y, seen.pose.position.z])
        order = self.grasp_order(name)
        yaw_e = yaw_of(r_e)
        yaw_t = yaw_of(r_o) + res["yaw_offset"]
        yaw_t = yaw_e if order == 0 else yaw_e + math.remainder(yaw_t - yaw_e, 2 * math.pi / order)
        r_truth = rot_z(yaw_t)
        if self.grasp_target is not None:
            q, tp = self.grasp_target.pose.orientation, self.grasp_target.pose.position
            r_c = quat_to_rot((q.x, q.y, q.z, q.w))
            t_c = np.array([tp.x, tp.y, tp.z])
            # E^-1 T, then the truth (its table point, yaw_t) times that
            r_rel = rot_z(yaw_e).T @ r_c
            t_rel = rot_z(yaw_e).T @ (t_c - np.array([t_e[0], t_e[1], 0.0]))
            r_t = r_truth @ r_rel
            t_t = np.array([t_o[0], t_o[1], 0.0]) + r_truth @ t_rel
            res["grasp_tilt_deg"] = math.degrees(math.acos(max(-1.0, min(1.0, -r_c[2, 2]))))
            res["grasp_vs_own_target_mm"] = 1000 * float(np.linalg.norm(t_g - t_c))
            res["grasp_vs_own_target_deg"] = math.degrees(rot_angle(r_g.T @ r_c))
        else:  # no grasp chosen (refused): against the vertical pre-grasp of the truth
            offset = rospy.get_param("/grasp_approach/offset", 0.15)
            r_t = r_truth @ np.diag([1.0, -1.0, -1.0])
            t_t = t_o + np.array([0, 0, offset])
        res["grasp_mm"] = 1000 * float(np.linalg.norm(t_g - t_t))
        res["grasp_deg"] = math.degrees(rot_angle(r_g.T @ r_t))
        self.stop(p)
        done.set()
        th.join()
        return ok

    def home(self):
        """The arm back to its start (all joints 0: upright, out of the camera's view) and the head to
        its start (the overview of the table), for the next object."""
        h = self.cfg["home"]
        arm, head = Float64MultiArray(), Float64MultiArray()

        def law(q, q0):
            e = [a - b for a, b in zip(q, q0)]
            return e, [max(-h["max_velocity"], min(h["max_velocity"], -h["gain"] * x)) for x in e]

        def at_home():
            if self.arm_q is None or self.head_q is None or self.head_q0 is None:
                return False
            ea, arm.data = law(self.arm_q, [0.0] * len(self.arm_q))
            eh, head.data = law(self.head_q, self.head_q0)
            if max(abs(x) for x in ea + eh) < h["tolerance_rad"]:
                return True
            self.arm_pub.publish(arm)
            self.head_pub.publish(head)
            time.sleep(1 / 30.0)
            return False
        ok = self.wait(at_home, h["deadline_s"], "the arm and the head back at their start")
        arm.data, head.data = [0.0] * 7, [0.0, 0.0]
        self.arm_pub.publish(arm)
        self.head_pub.publish(head)
        return ok

    def servo_launch(self, *args):
        """roslaunch demo_servo.launch with the demo's gaze parameters. Every such launch loads
        config/servo.yaml and then these over it, so that one starting while the other's nodelet reads
        its parameters gives it the same values."""
        vmax = "[%s]" % ", ".join(str(v) for v in self.cfg["gaze_max_velocity"])
        extra = self.cfg.get("gaze_params") or {}
        return ["roslaunch", "neurodyn", "demo_servo.launch", "gaze_max_velocity:=" + vmax,
                "gaze_params:={%s}" % ", ".join(f"{k}: {v}" for k, v in extra.items())] + list(args)

    def bring_up(self, name, grasp=True):
        """The controllers for one object, up before its find: the GazeController, then (grasp) a
        GraspApproach with the object's turn symmetry, idle until the demo hands it a pose; one after
        the other, so that neither launch's parameters land while the other's nodelet reads its own.
        The time from find starts once both are running, as a robot's controllers are before anyone
        asks for an object."""
        self.gaze_state = ""
        gaze = self.spawn(self.servo_launch("grasp:=false", "manager:=gaze_manager"), "gaze_" + name)
        self.wait(lambda: self.gaze_state != "", self.cfg["deadline_start_s"], "the GazeController up", fatal=True)
        arm = None
        if grasp:
            self.grasp_state = ""
            arm = self.spawn(self.grasp_cmd(name), f"grasp_{name}_1")
            self.wait(lambda: self.grasp_state.startswith("idle"), self.cfg["deadline_start_s"], "GraspApproach up",
                      fatal=True)
        return gaze, arm

    def look_for(self, name, res):
        """find: restricts recognition to the object's label (the fields start over), waits until it is
        RECOGNIZED and the head has settled on it, then measures the gaze and the pose the arm will reach
        for. Times in res are from the find [s]. False when it was not recognised."""
        label = res["label"]
        with self.lock:
            before = self.recs[-1][1].iterations if self.recs else 0
        t_start = time.monotonic()
        res["t_find"] = t_start - T0
        i0 = len(self.recs)
        if self.have_find:
            r = self.find(FindRequest(label=label))
            if not r.success:
                raise DemoError(f"/recognizer/find {label} refused: {r.message}")
        else:
            self.reset()
        log(f"find '{label}'", self.scen_t)
        # Only decisions after the fields started over count (the loop's iteration count falls): one
        # already on its way would otherwise count for an object the recogniser was looking at.
        if before > 1:
            def started_over():
                with self.lock:
                    its = [m.iterations for _, m in self.recs[i0:]]
                k = next((j for j, n in enumerate(its) if n < before), None)
                if k is not None:
                    started_over.at = i0 + k
                return k is not None
            if self.wait(started_over, 10.0, f"the recogniser starting over for '{label}'"):
                i0 = started_over.at
        res["recognised"] = self.wait(lambda: self.recognised_now(label, i0), self.cfg["deadline_recognise_s"],
                                      f"'{label}' recognised")
        with self.lock:
            seen = [m.label for _, m in self.recs[i0:] if m.state == Recognition.RECOGNIZED]
        res["labels_seen"] = sorted(set(seen))
        if not res["recognised"]:
            res["time_s"] = time.monotonic() - t_start
            return False
        res["recognise_s"] = time.monotonic() - t_start
        log(f"recognised '{label}' after {res['recognise_s']:.1f} s; the head turns to it", self.scen_t)
        res["settled"] = self.settle(label, self.cfg["deadline_settle_s"])
        res["settle_s"] = time.monotonic() - t_start
        log(f"the head {'settled' if res['settled'] else 'did not settle'} on '{label}' after {res['settle_s']:.1f} s",
            self.scen_t)
        res.update(self.measure(name, label))
        res["measured_s"] = time.monotonic() - t_start
        log(f"gaze on '{label}': {fmt(res['gaze_px'])} px off the centre (ground truth), "
            f"pose {fmt(res['pose_mm'])} mm / {fmt(res['pose_deg'])} deg ({res['pose_samples']} poses; "
            f"{res['measured_s']:.1f} s since find)", self.scen_t)
        return True

    def follow(self):
        """The head follows the pushed object: found, settled on, pushed by the hand and passed over by it;
        then the head goes back to its start. The figures go to results[name]["follow"]."""
        name = self.cfg["push"]["name"]
        fol = {"label": self.results[name]["label"]}
        self.results[name]["follow"] = fol
        gaze, _ = self.bring_up(name + "_follow", grasp=False)
        if self.look_for(name, fol):
            self.save_overlay(f"overlay_gaze_{name}", doc=False)
            self.capture("rviz_3_gaze")
            self.follow_push(name, fol["label"], fol)
            fol["after_push_settled"] = self.settle(fol["label"], self.cfg["deadline_settle_s"])
            after = self.measure(name, fol["label"])
            fol["after_push_pose_mm"], fol["after_push_pose_deg"] = after["pose_mm"], after["pose_deg"]
            fol["after_push_gaze_px"] = after["gaze_px"]
            log(f"after the push: gaze {fmt(after['gaze_px'])} px, pose {fmt(after['pose_mm'])} mm / "
                f"{fmt(after['pose_deg'])} deg", self.scen_t)
        self.stop(gaze)
        self.home()

    def find_all(self):
        self.wait(lambda: self.tf.can_transform("workspace", "gripper_frame", rospy.Time(0)), 30, "tf of the arm",
                  fatal=True)
        self.follow()
        for k, name in enumerate(self.cfg["find"]):
            res = self.results[name]
            label = res["label"]
            gaze, arm = self.bring_up(name)
            if not self.look_for(name, res):
                self.stop(gaze)
                self.stop(arm)
                self.home()
                continue
            self.save_overlay(f"overlay_gaze_{name}", doc=False)
            self.stop(gaze)  # the head holds still while the arm crosses its view
            ok = self.grasp(name, label, self.cfg["deadline_reach_s"], arm, res["t_find"] + T0)
            log(f"arm {'at' if ok else 'short of'} the pre-grasp pose of '{label}' ({res.get('grasp_state')}): "
                f"{fmt(res.get('grasp_mm'))} mm / {fmt(res.get('grasp_deg'), '.2f')} deg from the ground truth's; "
                f"{fmt(res.get('time_s'))} s from find to {res.get('grasp_state')} "
                f"({self.phase_line(res)})", self.scen_t)
            self.capture(f"rviz_{5 + k}_grasp_{name}")
            if k < len(self.cfg["find"]) - 1:
                self.home()

    @staticmethod
    def phase_line(res):
        """When each step came, in s from the find: recognised, settled, measured, then the approach's states."""
        steps = [("recognised", res.get("recognise_s")), ("settled", res.get("settle_s")),
                 ("measured", res.get("measured_s"))] + [(k, v) for k, v in res.get("approach_s", {}).items()]
        return ", ".join(f"{k} {v:.1f}" for k, v in steps if v is not None)

    # --- rviz under Xvfb --------------------------------------------------------------------------
    def start_rviz(self):
        self.display = None
        if self.args.no_rviz:
            return
        for n in range(90, 140):
            if not os.path.exists(f"/tmp/.X11-unix/X{n}") and not os.path.exists(f"/tmp/.X{n}-lock"):
                self.display = f":{n}"
                break
        if self.display is None:
            raise DemoError("no free X display for Xvfb")
        self.xvfb = self.spawn(["Xvfb", self.display, "-screen", "0", "1500x1000x24", "-nolisten", "tcp"], "xvfb")
        self.wait(lambda: os.path.exists(f"/tmp/.X11-unix/X{self.display[1:]}"), 10, "Xvfb", fatal=True)
        self.rviz_starts = 0
        self.launch_rviz()

    def launch_rviz(self):
        env = dict(os.environ, DISPLAY=self.display, LIBGL_ALWAYS_SOFTWARE="1")
        logf = open(os.path.join(self.out, "rviz.log"), "a" if self.rviz_starts else "w")
        self.rviz = subprocess.Popen(["rviz", "-d", self.args.rviz], stdout=logf, stderr=subprocess.STDOUT, env=env,
                                     start_new_session=True)
        self.rviz_starts += 1
        self.children.append(self.rviz)

    def capture(self, name):
        if self.display is None:
            return
        if self.rviz.poll() is not None:
            # Mesa's software renderer (llvmpipe) has been seen to crash rviz now and then; one restart
            # per capture, with time to load its displays, keeps the pictures.
            log(f"rviz has exited (code {self.rviz.returncode}, see rviz.log); starting it again for {name}")
            self.launch_rviz()
            time.sleep(8.0)
            if self.rviz.poll() is not None:
                log(f"MISSED: capture {name}: rviz has exited again (see rviz.log)")
                return
        time.sleep(2.0)  # rviz draws the held scene
        path = os.path.join(self.out, name + ".png")
        r = subprocess.run(["import", "-window", "root", path], env=dict(os.environ, DISPLAY=self.display),
                           capture_output=True, text=True)
        self.save_overlay(name.replace("rviz_", "overlay_"))
        if r.returncode == 0:
            self.captures.append(path)
            log(f"captured {path}")
        else:
            log(f"MISSED: capture {name}: {r.stderr.strip()}")

    def save_overlay(self, name, doc=True):
        m = getattr(self, "overlay", None)
        if m is None or m.encoding not in ("bgr8", "rgb8"):
            return
        a = np.frombuffer(m.data, dtype=np.uint8).reshape(m.height, m.width, 3)
        if m.encoding == "bgr8":
            a = a[:, :, ::-1]
        path = os.path.join(self.out, name + ".png")
        PilImage.fromarray(np.ascontiguousarray(a)).save(path)
        if doc:
            self.overlays.append(path)

    def write_doc_images(self):
        """Small pictures for the README (OUT/doc): an rviz capture at the grasp, the overlay at 4 phases."""
        d = os.path.join(self.out, "doc")
        os.makedirs(d, exist_ok=True)
        for path in self.captures:
            if "grasp" in path or "table" in path:
                img = PilImage.open(path).convert("RGB")
                img = img.resize((750, 750 * img.height // img.width), PilImage.LANCZOS)
                # rviz_2_table.png -> demo_table.png: the names the README shows
                name = "demo_" + os.path.basename(path)[len("rviz_"):].split("_", 1)[1]
                img.quantize(colors=256).save(os.path.join(d, name), optimize=True)
        if self.overlays:
            tiles = [PilImage.open(p).convert("RGB").resize((320, 240), PilImage.LANCZOS) for p in self.overlays[:4]]
            strip = PilImage.new("RGB", (320 * len(tiles) + 4 * (len(tiles) - 1), 240), (255, 255, 255))
            for i, t in enumerate(tiles):
                strip.paste(t, (i * 324, 0))
            strip.quantize(colors=192).save(os.path.join(d, "demo_overlay_phases.png"), optimize=True)
        log(f"wrote the README's pictures to {d}")

    # --- the end ----------------------------------------------------------------------------------
    def write_gif(self):
        """The overlay stream as an animated GIF: frames that barely differ from the last kept one are
        dropped (the scene holds still while the robot works), then at most max_frames, evenly."""
        if not self.gif_frames:
            log("MISSED: no overlay images for the GIF")
            return
        g = self.cfg["gif"]
        kept, last = [], None
        for f in self.gif_frames:
            a = np.asarray(f, dtype=np.int16)
            if last is None or np.mean(np.abs(a - last)) >= g["min_change"]:
                kept.append(f)
                last = a
        if len(kept) > g["max_frames"]:
            kept = [kept[int(i * len(kept) / g["max_frames"])] for i in range(g["max_frames"])]
        path = os.path.join(self.out, "demo.gif")
        frames = [f.convert("P", palette=PilImage.ADAPTIVE, colors=g["colours"]) for f in kept]
        frames[0].save(path, save_all=True, append_images=frames[1:], duration=int(1000 / g["fps"]), loop=0,
                       optimize=True)
        log(f"wrote {path}: {len(frames)} of {len(self.gif_frames)} frames, {os.path.getsize(path) / 1e6:.1f} MB")

    def summary(self):
        def f(v, fmt):
            return "-" if v is None else format(v, fmt)
        rows = ["| object | recognised | pose error mm / deg | gaze error px | grasp-approach error mm / deg | grasp "
                "| time s |", "|---|---|---|---|---|---|---|"]
        for name in self.cfg["find"]:
            r = self.results[name]
            rec = "yes" if r.get("recognised") else "no" + (f" (saw {', '.join(r.get('labels_seen', [])) or 'none'})")
            rows.append(f"| {r['label']} | {rec} | {f(r.get('pose_mm'), '.1f')} / {f(r.get('pose_deg'), '.1f')} | "
                        f"{f(r.get('gaze_px'), '.1f')} | {f(r.get('grasp_mm'), '.1f')} / {f(r.get('grasp_deg'), '.2f')}"
                        f" | {r.get('grasp_state', '-')}, tilt {f(r.get('grasp_tilt_deg'), '.0f')} deg | "
                        f"{f(r.get('time_s'), '.1f')} |")
        steps = ["recognised", "settled", "measured", "approaching", "second look", "final descent", "reached"]
        rows += ["", "| object | " + " | ".join(steps) + " |", "|---|" + "---|" * len(steps)]
        for name in self.cfg["find"]:
            r = self.results[name]
            a = {k.replace("approaching: ", ""): v for k, v in r.get("approach_s", {}).items()}
            vals = [r.get("recognise_s"), r.get("settle_s"), r.get("measured_s")] + [a.get(k) for k in steps[3:]]
            rows.append(f"| {r['label']} | " + " | ".join(f(v, '.1f') for v in vals) + " |")
        push = self.results[self.cfg["push"]["name"]].get("follow", {})
        notes = []
        if "push_worst_px" in push:
            notes.append(f"Following (before the grasps): '{push['label']}' found, recognised after "
                         f"{f(push.get('recognise_s'), '.1f')} s, the head settled after {f(push.get('settle_s'), '.1f')} s "
                         f"({f(push.get('gaze_px'), '.1f')} px off the centre). While pushed and passed over by the hand "
                         f"({push['push_wall_s']:.1f} s), it was at worst "
                         f"{push['push_worst_px']:.1f} px off the image centre (ground truth); other labels reported: "
                         f"{', '.join(push['push_other_labels']) or 'none'}; {push['push_lost_frames']} of "
                         f"{push['push_frames']} frames not RECOGNIZED; after the push the head "
                         f"{'settled' if push.get('after_push_settled') else 'did not settle'} "
                         f"({f(push.get('after_push_gaze_px'), '.1f')} px), pose {f(push.get('after_push_pose_mm'), '.1f')} "
                         f"mm / {f(push.get('after_push_pose_deg'), '.1f')} deg. The head then went back to its start, "
                         "and the grasps below each began with a find from there.")
        notes.append("Pose error: median over the settled frames of the recogniser's ~object_pose against the "
                     "gt/<name> frame (table distance; yaw relative to the learned view). Gaze error: mean distance "
                     "of the object's visible pixels' centroid from the image centre once settled. Grasp-approach "
                     "error: gripper_frame against the chosen grasp (~grasp_target relative to the pose the arm reached for) "
                     "carried onto the ground truth, its yaw taken modulo the grasp's symmetry. Grasp: the approach's "
                     "last state and the chosen grasp's tilt from vertical. Time: from find "
                     "to the approach's state `reached` (the arm at its pre-grasp pose; wall clock, load "
                     f"{os.getloadavg()[0]:.1f}); the second table gives when each step came, in s from the find.")
        notes.append(f"Recogniser: view {self.view}, depth {'on' if self.depth else 'off'}; angles compare modulo "
                     "the object's turn symmetry (catalogue).")
        if not self.have_find:
            notes.append("No /recognizer/find: each object was looked for by a reset, so another learned object "
                         "may have won.")
        text = "\n".join(rows) + "\n\n" + "\n\n".join(notes) + "\n"
        with open(os.path.join(self.out, "summary.md"), "w") as fh:
            fh.write(text)
        with open(os.path.join(self.out, "summary.json"), "w") as fh:
            json.dump({"objects": self.results, "events": self.events, "load": os.getloadavg(),
                       "wall_s": time.monotonic() - T0}, fh, indent=1)
        print("\n" + text, flush=True)

    def shutdown(self):
        for p in reversed(self.children):
            try:
                self.stop(p)
            except Exception:  # noqa: BLE001  (cleaning up whatever state the run ended in)
                pass


def main():
    share = rospkg.RosPack().get_path("neurodyn")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--config", default=os.path.join(share, "config", "demo.yaml"))
    ap.add_argument("--rviz", default=os.path.join(share, "rviz", "neurodyn.rviz"))
    ap.add_argument("--no-rviz", action="store_true")
    args = ap.parse_args()
    if not args.no_rviz and not (shutil.which("Xvfb") and shutil.which("rviz") and shutil.which("import")):
        print("demo: needs Xvfb, rviz and ImageMagick's import (scripts/install_deps.sh)", file=sys.stderr)
        return 2
    demo = Demo(args)
    try:
        demo.start_ros()
        demo.start()
        demo.start_rviz()
        demo.teach()
        demo.find_all()
        demo.hold(float("nan"))
        demo.write_gif()
        demo.write_doc_images()
        demo.summary()
        return 0
    except DemoError as e:
        log(f"FAILED: {e}")
        return 1
    finally:
        demo.shutdown()
        rospy.signal_shutdown("done")


if __name__ == "__main__":
    sys.exit(main())
