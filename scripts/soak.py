#!/usr/bin/python3
"""Issue 8's soak driver (test/soak/soak.launch, make soak).

Counts the camera's frames (camera_info, one per image, same stamp) and the recogniser's answers to
them (recognition messages carrying the image's stamp); a frame without an answer is dropped. Latency
is answer arrival minus image stamp. Every --learn_every s it teaches a new label where the recogniser
attends; every --forget_every s it forgets the oldest, keeping the memory from growing without bound.
Resident memory of the recogniser's manager is read from /proc. Prints one line per window and a JSON
summary at the end (also written to --out when given)."""
import argparse
import json
import os
import threading
import time
import xmlrpc.client

import rosgraph
import rospy
from sensor_msgs.msg import CameraInfo
from neurodyn.msg import Recognition
from neurodyn.srv import Forget, Learn


NAMES = {Recognition.SEARCHING: 'searching', Recognition.DECIDING: 'deciding',
         Recognition.RECOGNIZED: 'recognized', Recognition.LOST: 'lost'}


def rss_kb(pid):
    with open('/proc/%d/status' % pid) as f:
        for line in f:
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
    return -1


def node_pid(name):
    master = rosgraph.Master('/soak')
    uri = master.lookupNode(name)
    code, _, pid = xmlrpc.client.ServerProxy(uri).getPid('/soak')
    return pid


def pct(values, q):
    if not values:
        return float('nan')
    v = sorted(values)
    return v[min(len(v) - 1, int(q / 100.0 * len(v)))]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--duration', type=float, default=600)
    ap.add_argument('--window', type=float, default=60)
    ap.add_argument('--learn_every', type=float, default=20)
    ap.add_argument('--forget_every', type=float, default=50)
    ap.add_argument('--warmup', type=float, default=30)
    ap.add_argument('--out', default='')
    args, _ = ap.parse_known_args(rospy.myargv()[1:])
    rospy.init_node('soak')
    lock = threading.Lock()
    frames = {}      # stamp -> wall time seen
    answers = {}     # stamp -> latency [s]
    answers_state = {}  # stamp -> state of the answer
    counted_states = {}

    def on_info(m):
        with lock:
            frames[m.header.stamp.to_nsec()] = time.time()

    def on_rec(m):
        now = rospy.Time.now()
        with lock:
            k = m.header.stamp.to_nsec()
            if k in frames and k not in answers:
                answers[k] = (now - m.header.stamp).to_sec()
                answers_state[k] = m.state

    rospy.Subscriber('/camera/camera_info', CameraInfo, on_info, queue_size=100)
    rospy.Subscriber('/recognizer/recognition', Recognition, on_rec, queue_size=100)
    rospy.wait_for_service('/recognizer/learn', 60)
    learn = rospy.ServiceProxy('/recognizer/learn', Learn)
    forget = rospy.ServiceProxy('/recognizer/forget', Forget)
    deadline = time.time() + 60
    while not rospy.is_shutdown() and time.time() < deadline:
        with lock:
            if len(frames) > 30:
                break
        time.sleep(0.1)
    pid = node_pid('/recognizer_manager')
    t0 = time.time()
    rss_start = rss_kb(pid)
    learned, windows, rss_after_warmup = [], [], None
    next_learn, next_forget, next_window, k = t0 + 2, t0 + args.forget_every, t0 + args.window, 0
    win_start = t0
    rospy.loginfo('soak: %.0f s, windows of %.0f s, recogniser pid %d, RSS %d kB', args.duration,
                  args.window, pid, rss_start)
    n_windows = max(1, int(args.duration // args.window))
    while not rospy.is_shutdown() and len(windows) < n_windows:
        now = time.time()
        if now >= next_learn:
            label = 'soak%d' % k
            k += 1
            try:
                r = learn(label=label)
                if r.success:
                    learned.append(label)
            except rospy.ServiceException as e:
                rospy.logwarn('soak: learn %s: %s', label, e)
            next_learn += args.learn_every
        if now >= next_forget and learned:
            try:
                forget(label=learned.pop(0))
            except rospy.ServiceException as e:
                rospy.logwarn('soak: forget: %s', e)
            next_forget += args.forget_every
        if rss_after_warmup is None and now >= t0 + args.warmup:
            rss_after_warmup = rss_kb(pid)
        if now >= next_window:
            time.sleep(1.0)  # answers to the window's last frames arrive
            with lock:
                ks = [s for s, t in frames.items() if win_start <= t < next_window]
                lat = [answers[s] * 1000 for s in ks if s in answers]
                for s in ks:
                    if s in answers:
                        counted_states[answers_state[s]] = counted_states.get(answers_state[s], 0) + 1
            w = {'t_end_s': round(next_window - t0), 'frames': len(ks), 'fps': round(len(ks) / args.window, 2),
                 'dropped': len(ks) - len(lat), 'p50_ms': round(pct(lat, 50), 2),
                 'p90_ms': round(pct(lat, 90), 2), 'p99_ms': round(pct(lat, 99), 2),
                 'max_ms': round(max(lat) if lat else float('nan'), 2), 'rss_kb': rss_kb(pid),
                 'labels': len(learned)}
            windows.append(w)
            rospy.loginfo('soak window %s', json.dumps(w))
            win_start, next_window = next_window, next_window + args.window
        time.sleep(0.05)
    rss_end = rss_kb(pid)
    total_frames = sum(w['frames'] for w in windows)
    total_dropped = sum(w['dropped'] for w in windows)
    summary = {'duration_s': args.duration, 'frames': total_frames, 'dropped': total_dropped,
               'rss_start_kb': rss_start, 'rss_after_warmup_kb': rss_after_warmup, 'rss_end_kb': rss_end,
               'rss_growth_after_warmup': round((rss_end - rss_after_warmup) / rss_after_warmup, 4)
               if rss_after_warmup else None,
               'learned_total': k, 'states': {NAMES.get(s, str(s)): n for s, n in sorted(counted_states.items())}, 'windows': windows}
    print('SOAK SUMMARY ' + json.dumps(summary), flush=True)
    if args.out:
        with open(args.out, 'w') as f:
            json.dump(summary, f, indent=1)


if __name__ == '__main__':
    main()
