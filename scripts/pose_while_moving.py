#!/usr/bin/python3
"""The recogniser's table pose of each object while the head moves, from a demo's rosbag (make demo
writes out/demo/demo.bag): every /recognizer/object_pose against the ground truth (/gt/poses, the
scenario's order) at the nearest stamp, split by the head's speed then (/joint_states: head_pan_joint,
head_tilt_joint). Prints per object the median and 95th percentile position error [mm] of the frames
with the head turning faster than --moving rad/s, and of those with it still.

    scripts/pose_while_moving.py out/demo/demo.bag [--moving 0.05] [--config FILE]  (default the package's config/demo.yaml)
"""
import argparse
import bisect
import math
import os

import numpy as np
import rosbag
import rospkg
import yaml


def main():
    share = rospkg.RosPack().get_path("neurodyn")  # the package's share folder (source or install)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bag")
    ap.add_argument("--moving", type=float, default=0.05, help="head speed [rad/s] above which it is turning")
    ap.add_argument("--config", default=os.path.join(share, "config", "demo.yaml"))
    args = ap.parse_args()
    with open(args.config) as f:
        cfg = yaml.safe_load(f)
    scen = cfg["scenario"]
    with open(scen if "/" in scen else os.path.join(share, "config", "scenarios", scen + ".yaml")) as f:
        names = [o.get("name", o["object"]) for o in yaml.safe_load(f)["objects"]]
    label_to_name = {t["label"]: t["name"] for t in cfg["teach"]}

    gt_t, gt = [], []
    head_t, head_v = [], []
    poses = []  # (t, label, x, y)
    label_at = []  # (t, label) from recognition, to name each pose
    with rosbag.Bag(args.bag) as bag:
        for topic, m, _ in bag.read_messages(["/gt/poses", "/joint_states", "/recognizer/object_pose",
                                               "/recognizer/recognition"]):
            t = m.header.stamp.to_sec()
            if topic == "/gt/poses":
                gt_t.append(t)
                gt.append([(p.position.x, p.position.y) for p in m.poses])
            elif topic == "/joint_states":
                v = dict(zip(m.name, m.velocity))
                head_t.append(t)
                head_v.append(math.hypot(v.get("head_pan_joint", 0.0), v.get("head_tilt_joint", 0.0)))
            elif topic == "/recognizer/recognition":
                if m.state == 2:
                    label_at.append((t, m.label))
            else:
                poses.append((t, m.pose.position.x, m.pose.position.y))
    labels = dict(label_at)
    rows = {}
    for t, x, y in poses:
        label = labels.get(t)
        name = label_to_name.get(label)
        if name is None or not gt_t:
            continue
        i = min(max(bisect.bisect_left(gt_t, t), 0), len(gt_t) - 1)
        j = min(max(bisect.bisect_left(head_t, t), 0), len(head_t) - 1) if head_t else None
        gx, gy = gt[i][names.index(name)]
        speed = head_v[j] if j is not None else 0.0
        rows.setdefault(name, {"moving": [], "still": []})["moving" if speed > args.moving else "still"].append(
            1000 * math.hypot(x - gx, y - gy))
    print(f"object_pose against the ground truth, head turning faster than {args.moving} rad/s or not [mm]:")
    for name, r in rows.items():
        def stat(v):
            return f"n {len(v):4d}  median {np.median(v):6.1f}  p95 {np.percentile(v, 95):6.1f}" if v else "n    0"
        print(f"  {name:8s} moving: {stat(r['moving'])} | still: {stat(r['still'])}")
    speeds = [v for v in head_v if v > args.moving]
    if speeds:
        print(f"head speed while turning: median {np.median(speeds):.3f}, max {max(speeds):.3f} rad/s")


if __name__ == "__main__":
    main()
