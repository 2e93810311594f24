#!/usr/bin/python3
"""Issue 8's soak driver (test/soak/soak.launch, make soak).

Counts the camera's frames (camera_info, one per image, same stamp) and the recogniser's answers to
them (recognition messages carrying the image's stamp); a frame without an answer is dropped. Where it
was dropped comes from roscpp's topic statistics (/statistics, soak.launch turns them on) of the
recogniser's image subscription: `queue_dropped` frames reached the recogniser and were pushed out of
its input queue by newer ones while it worked on an older frame (by design: it keeps up with the
newest); `not_delivered` frames never reached its subscription (publisher queue, transport). The mean
time the recogniser spent per frame comes from its diagnostics. Latency is answer arrival minus image
stamp. Every --learn_every s it teaches a new label where the recogniser attends; once --max_labels
are held it forgets the oldest after each learn, so that the memory keeps one size after warm-up and
resident memory is compared like with like. Resident memory of the recogniser's manager is read from
/proc (VmRSS, and of it the anonymous part). Prints one line per window and a JSON summary at the end
(also written to --out when given)."""
import argparse
import json
import os
import threading
import time
import xmlrpc.client

import rosgraph
import rospy
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import TopicStatistics
from sensor_msgs.msg import CameraInfo
from neurodyn.msg import Recognition
from neurodyn.srv import Forget, Learn


NAMES = {Recognition.SEARCHING: 'searching', Recognition.DECIDING: 'deciding',
         Recognition.RECOGNIZED: 'recognized', Recognition.LOST: 'lost'}


def status_kb(pid, key='VmRSS:'):
    with open('/proc/%d/status' % pid) as f:
        for line in f:
            if line.startswith(key):
                return int(line.split()[1])
    return -1


def rss_kb(pid):
    return status_kb(pid)


def slope_kb_per_min(points):
    """Least-squares slope of (t [s], kB) points, in kB per minute; None for fewer than 2."""
    if len(points) < 2:
        return None
    n = float(len(points))
    mt = sum(t for t, _ in points) / n
    mv = sum(v for _, v in points) / n
    den = sum((t - mt) ** 2 for t, _ in points)
    return round(60.0 * sum((t - mt) * (v - mv) for t, v in points) / den, 1) if den > 0 else None


def node_pid(name):
    master = rosgraph.Master('/soak')
    uri = master.lookupNode(name)
    code, _, pid = xmlrpc.client.ServerProxy(uri).getPid('/soak')
    return pid


def call(proxy, timeout, **kw):
    """proxy(**kw), or None when it has not answered within timeout [s] (a recogniser stuck or gone must
    not stop the measurement; the call's thread is left behind)."""
    out = {}

    def run():
        try:
            out['r'] = proxy(**kw)
        except rospy.ServiceException as e:
            out['e'] = e
    t = threading.Thread(target=run, daemon=True)
    t.start()
    t.join(timeout)
    if 'e' in out:
        raise out['e']
    if t.is_alive():
        raise rospy.ServiceException('no answer within %.0f s' % timeout)
    return out['r']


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
    ap.add_argument('--max_labels', type=int, default=4)
    ap.add_argument('--warmup', type=float, default=120)
    ap.add_argument('--image_topic', default='/camera/image_raw')
    ap.add_argument('--manager', default='/recognizer_manager')
    ap.add_argument('--out', default='')
    args, _ = ap.parse_known_args(rospy.myargv()[1:])
    rospy.init_node('soak')
    lock = threading.Lock()
    frames = {}      # stamp -> wall time seen
    answers = {}     # stamp -> latency [s]
    answers_state = {}  # stamp -> state of the answer
    counted_states = {}
    stats = []       # (wall time of the window's end, delivered, dropped in the subscriber's queue)
    frame_ms = []    # (wall time, the recogniser's mean time per frame over its last report)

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

    def on_stats(m):
        if m.topic == args.image_topic and m.node_sub == args.manager:
            with lock:
                stats.append((time.time(), m.delivered_msgs, m.dropped_msgs))

    def on_diag(m):
        for st in m.status:
            if st.name.endswith('recognizer'):
                for kv in st.values:
                    if kv.key == 'time per frame [ms]':
                        with lock:
                            frame_ms.append((time.time(), float(kv.value)))

    rospy.Subscriber('/camera/camera_info', CameraInfo, on_info, queue_size=100)
    rospy.Subscriber('/statistics', TopicStatistics, on_stats, queue_size=100)
    rospy.Subscriber('/diagnostics', DiagnosticArray, on_diag, queue_size=100)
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
    pid = node_pid(args.manager)
    t0 = time.time()
    rss_start = rss_kb(pid)
    anon_start = status_kb(pid, 'RssAnon:')
    learned, windows, rss_after_warmup = [], [], None
    next_learn, next_window, k = t0 + 2, t0 + args.window, 0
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
                r = call(learn, 10, label=label)
                if r.success:
                    learned.append(label)
            except rospy.ServiceException as e:
                rospy.logwarn('soak: learn %s: %s', label, e)
            while len(learned) > args.max_labels:
                try:
                    call(forget, 10, label=learned.pop(0))
                except rospy.ServiceException as e:
                    rospy.logwarn('soak: forget: %s', e)
            next_learn += args.learn_every
        if now >= next_window:
            time.sleep(1.0)  # answers to the window's last frames arrive
            with lock:
                ks = [s for s, t in frames.items() if win_start <= t < next_window]
                lat = [answers[s] * 1000 for s in ks if s in answers]
                for s in ks:
                    if s in answers:
                        counted_states[answers_state[s]] = counted_states.get(answers_state[s], 0) + 1
                st = [(d, q) for t, d, q in stats if win_start <= t < next_window]
                fm = [v for t, v in frame_ms if win_start <= t < next_window]
            delivered, queue_dropped = sum(d for d, _ in st), sum(q for _, q in st)
            w = {'t_end_s': round(next_window - t0), 'frames': len(ks), 'fps': round(len(ks) / args.window, 2),
                 'dropped': len(ks) - len(lat), 'queue_dropped': queue_dropped,
                 'not_delivered': max(0, len(ks) - delivered) if st else None,
                 'node_ms_per_frame': round(sum(fm) / len(fm), 2) if fm else None,
                 'p50_ms': round(pct(lat, 50), 2),
                 'p90_ms': round(pct(lat, 90), 2), 'p99_ms': round(pct(lat, 99), 2),
                 'max_ms': round(max(lat) if lat else float('nan'), 2), 'rss_kb': rss_kb(pid),
                 'rss_anon_kb': status_kb(pid, 'RssAnon:'), 'labels': len(learned)}
            windows.append(w)
            if rss_after_warmup is None and next_window - t0 >= args.warmup:
                rss_after_warmup = w['rss_kb']
            rospy.loginfo('soak window %s', json.dumps(w))
            if w['frames'] == 0:
                rospy.logerr('soak: no camera frame in this window: the camera stopped')
            if w['frames'] > 0 and w['dropped'] == w['frames']:
                rospy.logerr('soak: the recogniser answered none of %d frames in this window; stopping', w['frames'])
                break
            win_start, next_window = next_window, next_window + args.window
        time.sleep(0.05)
    rss_end = rss_kb(pid)
    anon_end = status_kb(pid, 'RssAnon:')
    total_frames = sum(w['frames'] for w in windows)
    total_dropped = sum(w['dropped'] for w in windows)
    after = [w for w in windows if w['t_end_s'] >= args.warmup]
    summary = {'duration_s': args.duration, 'frames': total_frames, 'dropped': total_dropped,
               'queue_dropped': sum(w['queue_dropped'] for w in windows),
               'not_delivered': sum(w['not_delivered'] or 0 for w in windows),
               'warmup_s': args.warmup, 'max_labels': args.max_labels,
               'rss_max_after_warmup_kb': max((w['rss_kb'] for w in after), default=None),
               'rss_anon_start_kb': anon_start, 'rss_anon_after_warmup_kb': after[0]['rss_anon_kb'] if after else None,
               'rss_anon_end_kb': anon_end,
               'rss_anon_slope_after_warmup_kb_per_min': slope_kb_per_min([(w['t_end_s'], w['rss_anon_kb']) for w in after]),
               'stopped_answering': any(w['frames'] > 0 and w['dropped'] == w['frames'] for w in windows),
               'camera_stopped': any(w['frames'] == 0 for w in windows),
               'rss_slope_after_warmup_kb_per_min': slope_kb_per_min([(w['t_end_s'], w['rss_kb']) for w in after]),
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
