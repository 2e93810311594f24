#!/usr/bin/python3
"""The probe of test_overload.sh: feeds the recogniser (recognizer.launch, on a core shared with busy
processes) a rendered 640 x 480 picture faster than it can answer, and checks how it copes.

  overload_probe.py IMAGE.png [--measure S] [--bursts N]

1. Teaches the object in the middle of the picture (label "box") and lets it settle (5 s at 30 Hz).
2. Feeds at 2.5 times the rate the recogniser answers under this load (its own time per frame from
   its diagnostics; at least 30 Hz) for --measure s, and measures latency (answer arrival minus the
   frame's stamp), the share of frames answered, the RECOGNIZED answers, and the recogniser's counters.
3. Bursts: with the feed stopped and the recogniser idle, one full-size frame A and straight after it
   9 small ones (B1..B9, 64 x 48, so that all of them have arrived while it works on A). A queue of
   one answers A (or B1, when A was replaced before the recogniser took it) and then B9 only; a
   deeper queue answers B8 (and older) too.
Checks: answers never go back to an older frame; in every burst B9 is answered, in most with at most one other
frame; p99 latency within 3 times the recogniser's own slowest 1 s mean time per frame (the
target, 3 times its mean, is printed); latency does not grow over the run; RECOGNIZED answers keep
coming to the end; the recogniser's services are still known to the master at the end (not unloaded).
Prints "[ figures ]" lines and "overload: N failures"; exit status 0 only without failures."""
import argparse
import sys
import time

import numpy as np
import rosgraph
import rospy
from PIL import Image as PilImage
from sensor_msgs.msg import Image

from neurodyn.msg import Recognition
from neurodyn.srv import Learn
from probe_util import Probe as NodeProbe, check, failures, pct

class Probe(NodeProbe):
    def __init__(self, image_path):
        NodeProbe.__init__(self, 'overload_probe')
        rgb = np.asarray(PilImage.open(image_path).convert('RGB'))
        self.msg = Image(height=rgb.shape[0], width=rgb.shape[1], encoding='bgr8', step=rgb.shape[1] * 3,
                         data=np.ascontiguousarray(rgb[:, :, ::-1]).tobytes())
        self.msg.header.frame_id = 'camera_optical_frame'
        # The bursts' frames are small, so that all of them arrive while it works on a full-size frame:
        # on the starved core a 640 x 480 frame needs about 0.1 s to come through roscpp's socket.
        small = np.asarray(PilImage.fromarray(rgb).resize((64, 48), PilImage.BILINEAR))
        self.small = Image(height=48, width=64, encoding='bgr8', step=64 * 3,
                           data=np.ascontiguousarray(small[:, :, ::-1]).tobytes())
        self.small.header.frame_id = self.msg.header.frame_id
        self.sent = []      # (stamp ns, wall time published)
        self.answers = []   # (stamp ns, wall time arrived, state, label)
        # queue_size: the recogniser's own queue must do the dropping, not this publisher's
        self.pub = rospy.Publisher('/overload/image', Image, queue_size=20)
        rospy.Subscriber('/recognizer/recognition', Recognition, self.on_rec, queue_size=1000)

    def on_rec(self, m):
        now = time.time()
        with self.lock:
            self.answers.append((m.header.stamp.to_nsec(), now, m.state, m.label))

    def send(self, small=False):
        m = self.small if small else self.msg
        now = time.time()
        m.header.stamp = rospy.Time.from_sec(now)
        self.pub.publish(m)
        with self.lock:
            self.sent.append((m.header.stamp.to_nsec(), now))
        return m.header.stamp.to_nsec()

    def feed(self, rate, seconds):
        period, t = 1.0 / rate, time.time()
        end = t + seconds
        while t < end and not rospy.is_shutdown():
            self.send()
            t += period
            time.sleep(max(0.0, t - time.time()))

    def frame_ms(self, since, until=None):
        """The recogniser's 1 s means of its time per frame reported in [since, until)."""
        with self.lock:
            return [float(d['time per frame [ms]']) for t, d in self.diag
                    if t >= since and (until is None or t < until) and float(d.get('input rate [Hz]', 0)) > 0]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('image')
    ap.add_argument('--measure', type=float, default=30.0)
    ap.add_argument('--bursts', type=int, default=5)
    args = ap.parse_args(rospy.myargv()[1:])
    p = Probe(args.image)
    rospy.wait_for_service('/recognizer/learn', 60)
    learn = rospy.ServiceProxy('/recognizer/learn', Learn)
    # 1. teach: the recogniser needs a picture first
    deadline, res = time.time() + 30, None
    while time.time() < deadline:
        p.feed(10, 0.5)
        res = learn(label='box')  # no point or region: the middle of the picture, where the box is
        if res.success:
            break
    check(res is not None and res.success, 'learned the box: %s' % (res.message if res else 'no answer'))
    if not (res and res.success):
        return 1
    t_warm = time.time()
    p.feed(30, 5.0)
    warm = p.frame_ms(t_warm + 1.0)
    t_frame = sum(warm) / len(warm) if warm else 100.0
    rate = max(30.0, min(100.0, 2.5 * 1000.0 / t_frame))
    print('[ figures ] overload: the recogniser needs %.1f ms per frame under this load (warm-up); fed at %.0f Hz'
          % (t_frame, rate), flush=True)

    # 2. measure
    with p.lock:
        n_sent0, n_ans0 = len(p.sent), len(p.answers)
    d0 = p.last_diag()
    t0 = time.time()
    p.feed(rate, args.measure)
    t1 = time.time()
    time.sleep(1.0)  # the answers to the last frames
    with p.lock:
        sent = dict(p.sent[n_sent0:])
        answers = [a for a in p.answers[n_ans0:] if a[0] in sent]
    d1 = p.last_diag()
    lat = [(arr - s * 1e-9) * 1000.0 for s, arr, _, _ in answers]  # the stamp is the wall time sent
    fms = p.frame_ms(t0 + 1.0, t1 + 1.0)
    mean_ms = sum(fms) / len(fms) if fms else float('nan')
    worst_ms = max(fms) if fms else float('nan')
    n_sent, n_ans = len(sent), len(answers)
    recognised = [a for a in answers if a[2] == Recognition.RECOGNIZED and a[3] == 'box']
    p50, p90, p99, mx = pct(lat, 50), pct(lat, 90), pct(lat, 99), max(lat) if lat else float('nan')
    print('[ figures ] overload: %d frames in %.1f s (%.1f Hz), %d answered (%.1f %%), %d RECOGNIZED box'
          % (n_sent, t1 - t0, n_sent / (t1 - t0), n_ans, 100.0 * n_ans / max(1, n_sent), len(recognised)), flush=True)
    print('[ figures ] overload: the recogniser\'s time per frame %.1f ms mean, %.1f ms its slowest 1 s mean'
          % (mean_ms, worst_ms), flush=True)
    print('[ figures ] overload: latency p50 %.1f, p90 %.1f, p99 %.1f, max %.1f ms; p99 = %.2f x its mean frame time '
          '(target 3: %s)' % (p50, p90, p99, mx, p99 / mean_ms, 'met' if p99 <= 3 * mean_ms else 'MISSED'), flush=True)

    def counter(d, k):
        try:
            return int(d.get(k, '0'))
        except ValueError:
            return 0
    keys = ['images received since start', 'images skipped since start', 'images answered since start']
    delta = [counter(d1, k) - counter(d0, k) for k in keys]
    print('[ figures ] overload: its counters over the run: %d received, %d skipped (header.seq gaps), %d answered'
          % tuple(delta), flush=True)
    check(n_sent >= 1.5 * n_ans, 'overloaded: fed %d frames, %d answered (at least 1.5 times as many fed)'
          % (n_sent, n_ans))
    stamps = [a[0] for a in answers]
    check(all(b > a for a, b in zip(stamps, stamps[1:])), 'answers never go back to an older frame')
    check(bool(lat) and p99 <= 3 * worst_ms,
          'latency bounded: p99 %.1f ms within 3 x its slowest 1 s mean frame time (%.1f ms)' % (p99, 3 * worst_ms))
    third = max(1, len(lat) // 3)
    first, last = pct(lat[:third], 50), pct(lat[-third:], 50)
    check(last <= 2 * first + 3 * mean_ms, 'latency does not grow: median %.1f ms in the first third, %.1f ms in the '
          'last' % (first, last))
    late = [a for a in recognised if a[1] >= t1 - 10.0]
    check(len(late) >= 5, 'keeps recognising: %d RECOGNIZED answers in the last 10 s' % len(late))
    check(len(recognised) >= 0.5 * n_ans, 'RECOGNIZED in %d of %d answers' % (len(recognised), n_ans))

    # 3. bursts
    ok_bursts = 0
    newest = True
    for b in range(args.bursts):
        time.sleep(max(0.5, 3 * worst_ms / 1000.0))  # idle: everything sent so far is answered
        with p.lock:
            n0 = len(p.answers)
        burst = [p.send()]
        for _ in range(9):
            burst.append(p.send(small=True))
        deadline = time.time() + 10.0
        while time.time() < deadline:
            with p.lock:
                got = [a[0] for a in p.answers[n0:]]
            if burst[-1] in got:
                break
            time.sleep(0.01)
        time.sleep(max(0.3, 2 * worst_ms / 1000.0))
        with p.lock:
            got = [a[0] for a in p.answers[n0:] if a[0] in burst]
        which = ['A' if s == burst[0] else 'B%d' % burst.index(s) for s in got]
        newest &= burst[-1] in got
        ok_bursts += burst[-1] in got and len(got) <= 2
        print('[ figures ] overload: burst %d: answered %s' % (b + 1, ' '.join(which) or 'nothing'), flush=True)
    # A burst whose small frames happen to come in slower than it answers them is answered whole, which
    # is right for a queue of one too; a longer queue answers every burst whole. So: the newest frame of
    # every burst is answered, and most bursts are answered as A and B9 (with at most one frame between).
    check(newest, 'answers the newest frame: B9 answered in every burst')
    check(2 * ok_bursts > args.bursts, 'drops the stale frames: in %d of %d bursts B9 was answered with at most one '
          'other frame' % (ok_bursts, args.bursts))
    try:
        rosgraph.Master('/overload_probe').lookupService('/recognizer/learn')
        known = True
    except Exception:
        known = False
    check(known, 'the recogniser is still loaded (its services are known to the master)')
    with p.lock:
        n_end = len(p.answers)
    p.feed(30, 1.0)
    time.sleep(max(0.5, 3 * worst_ms / 1000.0))
    with p.lock:
        check(len(p.answers) > n_end, 'it still answers at the end')
    print('overload: %d failures' % len(failures), flush=True)
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
