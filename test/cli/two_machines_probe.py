#!/usr/bin/python3
"""The probe of test_two_machines.sh, run on the robot's computer (network namespace A, beside the
master and the controllers); the camera and the recogniser are on the other side of the link (B).

  two_machines_probe.py --ns-a NS --if-a IF --ns-b NS --if-b IF [--delay-ms 50] [--outage 3]

1. Teaches the box and the mug at their ground-truth pixels (the camera's object_ids, across the
   link), finds the box (/recognizer/find) and waits for the head to centre it: --settle-frames
   RECOGNIZED answers in a row whose median distance from the image centre is within --settle-px.
2. The link goes down (both ends of the veth pair) for --outage s and comes back. Both controllers
   must stop within 0.5 s of their input going stale (its newest stamp plus the controller's max_age):
   the head commands zero until the link is back, the grasp approach publishes no ~grasp_target
   (drive_arm is off: the simulated arm entering the view would drag the estimate) and its arm
   commands are zero; then, with nothing restarted, fresh recognitions reach this side again, the box
   is RECOGNIZED again, the gaze controller tracks again and the head holds it centred, and the grasp
   approach publishes fresh targets.
3. With --delay-ms (tc netem on both ends; the script passes it when the kernel has netem): the same
   for the mug (find, centre, outage, recovery) across a link that delays each way by that much.
Prints "[ figures ]" lines and "two machines: N failures"; exit status 0 only without failures."""
import argparse
import math
import subprocess
import sys
import time

import numpy as np
import rosgraph
import rospy
import xmlrpc.client
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import CameraInfo, Image, JointState
from std_msgs.msg import Float64MultiArray, String

from neurodyn.msg import Recognition
from neurodyn.srv import Find, Learn, LearnRequest
from probe_util import Probe as NodeProbe, check, failures, pct

T0 = time.time()


def log(msg):
    print('[%6.1f s] %s' % (time.time() - T0, msg), flush=True)


class Probe(NodeProbe):
    def __init__(self, args):
        NodeProbe.__init__(self, 'two_machines_probe')
        self.args = args
        self.recs = []    # (arrival wall time, Recognition)
        self.head = []    # (arrival, [rad/s])
        self.arm = []
        self.gaze_state = []   # (arrival, text)
        self.grasp_state = []
        self.joints = []    # (arrival, {joint: position}) from the camera's computer
        self.poses = []     # (arrival, the recogniser's object_pose): the grasp approach's input
        self.targets = []   # (arrival, the grasp approach's ~grasp_target): its output to a motion stack
        self.info = None
        self.n_info = 0
        self.ids = None
        rospy.Subscriber('/recognizer/recognition', Recognition, self.on_rec, queue_size=1000)
        rospy.Subscriber('/head/joint_velocity', Float64MultiArray,
                         lambda m: self.add(self.head, list(m.data)), queue_size=1000)
        rospy.Subscriber('/arm/joint_velocity', Float64MultiArray,
                         lambda m: self.add(self.arm, list(m.data)), queue_size=1000)
        rospy.Subscriber('/gaze_controller/state', String, lambda m: self.add(self.gaze_state, m.data),
                         queue_size=1000)
        rospy.Subscriber('/grasp_approach/state', String, lambda m: self.add(self.grasp_state, m.data),
                         queue_size=1000)
        rospy.Subscriber('/camera/camera_info', CameraInfo, self.on_info, queue_size=10)
        rospy.Subscriber('/joint_states', JointState, lambda m: self.add(self.joints, dict(zip(m.name, m.position))),
                         queue_size=100)
        rospy.Subscriber('/recognizer/object_pose', PoseStamped, lambda m: self.add(self.poses, m), queue_size=1000)
        rospy.Subscriber('/grasp_approach/grasp_target', PoseStamped, lambda m: self.add(self.targets, m),
                         queue_size=1000)

    def on_rec(self, m):
        self.add(self.recs, m)

    def on_info(self, m):
        with self.lock:
            self.info = m
            self.n_info += 1

    def on_ids(self, m):
        with self.lock:
            self.ids = np.frombuffer(m.data, dtype='<u2').reshape(m.height, m.width)

    def wait(self, pred, seconds):
        end = time.time() + seconds
        while time.time() < end:
            if pred():
                return True
            time.sleep(0.01)
        return pred()

    def centre(self):
        return (self.info.width - 1) / 2.0, (self.info.height - 1) / 2.0

    def ground_truth_pixels(self):
        """The box's and the mug's visible pixels' centroids in one id image (scenario order: 1, 2)."""
        with self.lock:
            self.ids = None
        sub = rospy.Subscriber('/camera/object_ids', Image, self.on_ids, queue_size=1, buff_size=2 ** 22)
        ok = self.wait(lambda: self.ids is not None, 30)
        sub.unregister()
        if not ok:
            return None
        out = {}
        for name, idx in (('box', 1), ('mug', 2)):
            ys, xs = np.nonzero(self.ids == idx)
            out[name] = (float(xs.mean()), float(ys.mean())) if len(xs) > 20 else None
        return out

    def settle(self, label, seconds):
        """Waits until the median distance from the image centre of the last --settle-frames answers,
        all RECOGNIZED as label, is within --settle-px (the median: one answer's estimate can be off by
        20 px on a loaded machine while the head holds still), counting from now. Returns (seconds
        taken, that median [px]) or None."""
        cx, cy = self.centre()
        with self.lock:
            i = len(self.recs)
        t0, run = time.time(), []
        end = t0 + seconds
        while time.time() < end:
            with self.lock:
                new = self.recs[i:]
                i = len(self.recs)
            for _, m in new:
                if m.state == Recognition.RECOGNIZED and m.label == label:
                    run = (run + [math.hypot(m.x - cx, m.y - cy)])[-self.args.settle_frames:]
                else:
                    run = []
                if len(run) == self.args.settle_frames and pct(run, 50) <= self.args.settle_px:
                    return time.time() - t0, pct(run, 50)
            time.sleep(0.01)
        return None

    def latency(self, since, until):
        """Recognition arrival here minus the image's stamp [ms], answers arrived in [since, until)."""
        with self.lock:
            return [(t - m.header.stamp.to_sec()) * 1000.0 for t, m in self.recs if since <= t < until]

    def rate(self, since, until):
        with self.lock:
            return sum(1 for t, _ in self.recs if since <= t < until) / max(1e-9, until - since)

    def ip(self, *cmd):
        r = subprocess.run(list(cmd), capture_output=True, text=True)
        if r.returncode != 0:
            log('%s: %s' % (' '.join(cmd), r.stderr.strip()))
        return r.returncode == 0

    def link(self, up):
        state = 'up' if up else 'down'
        a = self.ip('ip', '-n', self.args.ns_a, 'link', 'set', 'dev', self.args.if_a, state)
        b = self.ip('ip', '-n', self.args.ns_b, 'link', 'set', 'dev', self.args.if_b, state)
        return a and b

    def outage(self, label, phase):
        """The link down for --outage s, then up; the controllers' zeros and the recovery."""
        a = self.args
        max_age_gaze = rospy.get_param('/gaze_controller/max_age', 0.5)
        max_age_grasp = rospy.get_param('/grasp_approach/max_age', 1.0)
        diag_before = self.last_diag()
        t_down = time.time()
        check(self.link(False), '%s: the link is down (ip link set down on both ends)' % phase)
        time.sleep(a.outage)
        t_up = time.time()
        check(self.link(True), '%s: the link is up again after %.1f s' % (phase, t_up - t_down))
        with self.lock:
            recs = list(self.recs)
            head = list(self.head)
            arm = list(self.arm)
            grasp_state = list(self.grasp_state)
        # The gaze controller's input: recognitions; its newest stamp that arrived before the link came back.
        before = [m for t, m in recs if t < t_up]
        s_last = max(m.header.stamp.to_sec() for m in before)
        stale_at = s_last + max_age_gaze
        first_zero = None
        for t, v in head:
            if t < t_down or t >= t_up:
                continue
            if all(x == 0.0 for x in v):
                if first_zero is None:
                    first_zero = t
            else:
                first_zero = None  # a non-zero command after it: not yet held
        print('[ figures ] %s: last recognition stamped %.2f s after the link went down; the head commanded zero '
              '%.2f s after that stamp, %.2f s after its input went stale (max_age %.2f s)'
              % (phase, s_last - t_down, (first_zero or float('nan')) - s_last,
                 (first_zero or float('nan')) - stale_at, max_age_gaze), flush=True)
        check(first_zero is not None and first_zero <= stale_at + 0.5,
              '%s: the gaze controller commands zero within 0.5 s of stale input and holds it to the end of the '
              'outage' % phase)
        # The grasp approach's input: the recogniser's object_pose; its output: ~grasp_target (drive_arm
        # is off here: the simulated arm entering the view drags the recogniser's estimate).
        with self.lock:
            poses = [(t, m) for t, m in self.poses if t < t_up]
            targets = [t for t, m in self.targets if t_down <= t < t_up]
        p_last = max((m.header.stamp.to_sec() for _, m in poses), default=float('nan'))
        stale_grasp = p_last + max_age_grasp
        late_targets = [t for t in targets if t > stale_grasp + 0.5]
        arm_after = [v for t, v in arm if stale_grasp + 0.5 <= t < t_up]
        print('[ figures ] %s: grasp approach: its last ~grasp_target %.2f s after its input went stale (max_age '
              '%.2f s); %d arm commands from 0.5 s after that to the end of the outage (none while drive_arm is off), all '
              'zero: %s'
              % (phase, (max(targets) - stale_grasp) if targets else float('nan'), max_age_grasp, len(arm_after),
                 all(all(x == 0.0 for x in v) for v in arm_after)), flush=True)
        check(p_last == p_last and not late_targets and all(all(x == 0.0 for x in v) for v in arm_after),
              '%s: the grasp approach stops its target and commands zero within 0.5 s of stale input' % phase)
        # Recovery, nothing restarted.
        fresh = lambda: any(t >= t_up and m.header.stamp.to_sec() >= t_up for t, m in self.recs)
        ok = self.wait(fresh, 30)
        t_fresh = time.time()
        check(ok, '%s: fresh recognitions reach this side again (%.1f s after the link came back)'
              % (phase, t_fresh - t_up))
        recog = lambda: any(t >= t_up and m.state == Recognition.RECOGNIZED and m.label == label
                            for t, m in self.recs)
        check(self.wait(recog, 30), '%s: %s RECOGNIZED again (%.1f s after the link came back)'
              % (phase, label, time.time() - t_up))
        tracking = lambda: any(t >= t_up and s == 'tracking' for t, s in self.gaze_state)
        check(self.wait(tracking, 30), '%s: the gaze controller tracks again (%.1f s after the link came back)'
              % (phase, time.time() - t_up))
        target = lambda: any(t >= t_up and m.header.stamp.to_sec() >= t_up for t, m in self.targets)
        check(self.wait(target, 30), '%s: the grasp approach publishes fresh targets again (%.1f s after the link '
              'came back)' % (phase, time.time() - t_up))
        settled = self.settle(label, 30)
        check(settled is not None, '%s: the head holds the %s centred after the outage%s'
              % (phase, label, ' (median %.1f px over %d answers, %.1f s)' % (settled[1], a.settle_frames,
                                                                            settled[0]) if settled else ''))
        time.sleep(1.5)  # a diagnostics report after the recovery
        n0 = int(diag_before.get('images received since start', '0'))
        n1 = int(self.last_diag().get('images received since start', '0'))
        check(n1 > n0 > 0, '%s: the recogniser\'s counters went on (not reloaded): %d images received before the '
              'outage, %d after' % (phase, n0, n1))

    def explain(self, label, since):
        """What the answers, the controllers and the arm did since `since` (after a failed wait)."""
        cx, cy = self.centre()
        with self.lock:
            recs = [m for t, m in self.recs if t >= since]
            gaze = [s for t, s in self.gaze_state if t >= since]
            grasp = [s for t, s in self.grasp_state if t >= since]
        names = {Recognition.SEARCHING: 'S', Recognition.DECIDING: 'D', Recognition.RECOGNIZED: 'R',
                 Recognition.LOST: 'L'}
        print('  %d answers since; states %s' % (len(recs), ''.join(names.get(m.state, '?') for m in recs[-80:])))
        errs = ['%.0f' % math.hypot(m.x - cx, m.y - cy) for m in recs[-30:]
                if m.state == Recognition.RECOGNIZED and m.label == label]
        print('  the last RECOGNIZED %s answers\' distances from the centre [px]: %s' % (label, ' '.join(errs)))
        print('  gaze controller states: %s' % sorted(set(gaze)))
        print('  grasp approach states: %s' % grasp[-8:], flush=True)
        with self.lock:
            head = [v for t, v in self.head if t >= since]
        with self.lock:
            pans = [(t, j.get('head_pan_joint')) for t, j in self.joints if t >= since]
        print('  head pan since [rad]: %s' % ' '.join('%.3f' % p for _, p in pans[::max(1, len(pans) // 20)]))
        print('  head commands since: %d, non-zero %d, the last %s' % (
            len(head), sum(1 for v in head if any(x != 0.0 for x in v)), head[-1] if head else None))
        for node in ('/sim_manager', '/servo_manager'):  # the connections of the camera and the controllers
            try:
                uri = rosgraph.Master('/two_machines_probe').lookupNode(node)
                _, _, bus = xmlrpc.client.ServerProxy(uri).getBusInfo('/two_machines_probe')
                print('  %s: %s' % (node, [(b[1], b[2], b[4], b[5]) for b in bus if 'joint' in b[4]]), flush=True)
                for _ in range(2):  # bytes through each connection, 1 s apart
                    r = xmlrpc.client.ServerProxy(uri).getBusStats('/two_machines_probe')
                    print('  %s stats: %s' % (node, str(r)[:600]), flush=True)
                    time.sleep(1.0)
            except Exception as e:
                print('  %s: %s' % (node, e), flush=True)

    def run(self):
        a = self.args
        log('waiting for the camera across the link')
        if not check(self.wait(lambda: self.info is not None, 90), 'camera_info from the camera\'s computer'):
            return
        for s in ('/recognizer/learn', '/recognizer/find'):
            try:
                rospy.wait_for_service(s, 60)
            except rospy.ROSException:
                check(False, 'service %s' % s)
                return
        learn = rospy.ServiceProxy('/recognizer/learn', Learn)
        find = rospy.ServiceProxy('/recognizer/find', Find)
        if not check(self.wait(lambda: len(self.recs) > 5, 60), 'recognitions from the camera\'s computer'):
            return
        px = self.ground_truth_pixels()
        if not check(px is not None and None not in px.values(), 'ground-truth pixels of the box and the mug: %s'
                     % px):
            return
        for label in ('box', 'mug'):
            req = LearnRequest(label=label, use_point=True)
            req.point.x, req.point.y = px[label]
            res = learn(req)
            check(res.success, 'learned %s at (%.1f, %.1f) px: %s' % (label, px[label][0], px[label][1], res.message))
        cx, cy = self.centre()
        print('[ figures ] two machines: box learned %.1f px from the image centre, mug %.1f px'
              % (math.hypot(px['box'][0] - cx, px['box'][1] - cy), math.hypot(px['mug'][0] - cx, px['mug'][1] - cy)),
              flush=True)

        rounds = [('direct link', 'box', 0)]
        if a.delay_ms:
            rounds.append(('delayed link (%d ms each way)' % a.delay_ms, 'mug', a.delay_ms))
        for phase, label, delay in rounds:
            if delay:
                ok = all(self.ip('tc', '-n', ns, 'qdisc', 'replace', 'dev', dev, 'root', 'netem', 'delay',
                                 '%dms' % delay) for ns, dev in ((a.ns_a, a.if_a), (a.ns_b, a.if_b)))
                if not check(ok, 'tc netem: %d ms of delay each way' % delay):
                    break
            res = find(label=label)
            check(res.success, '%s: find %s: %s' % (phase, label, res.message))
            t_find = time.time()
            settled = self.settle(label, 60)
            if not check(settled is not None, '%s: the head centres the %s across the link' % (phase, label)):
                self.explain(label, t_find)
                return
            t_set = time.time()
            lat = self.latency(t_find, t_set)
            print('[ figures ] %s: the head centred the %s (median of %d answers in a row within %.0f px) %.1f s after '
                  'find, median %.1f px; %.1f answers/s here; recognition latency here (arrival minus image stamp) '
                  'p50 %.1f, p90 %.1f, max %.1f ms'
                  % (phase, label, a.settle_frames, a.settle_px, settled[0], settled[1], self.rate(t_find, t_set),
                     pct(lat, 50), pct(lat, 90), max(lat)), flush=True)
            self.outage(label, phase)
        if a.delay_ms:
            for ns, dev in ((a.ns_a, a.if_a), (a.ns_b, a.if_b)):
                subprocess.run(['tc', '-n', ns, 'qdisc', 'del', 'dev', dev, 'root'], capture_output=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--ns-a', required=True)
    ap.add_argument('--if-a', required=True)
    ap.add_argument('--ns-b', required=True)
    ap.add_argument('--if-b', required=True)
    ap.add_argument('--delay-ms', type=int, default=0)
    ap.add_argument('--outage', type=float, default=3.0)
    ap.add_argument('--settle-px', type=float, default=8.0)
    ap.add_argument('--settle-frames', type=int, default=10)
    args = ap.parse_args(rospy.myargv()[1:])
    Probe(args).run()
    print('two machines: %d failures' % len(failures), flush=True)
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
