#!/usr/bin/python3
"""The soak driver (test/soak/soak.launch, make soak).

Counts the camera's frames from the sequence numbers roscpp gives each camera_info (one per image,
numbered alike, same stamp: `published` is the span of numbers in a window, `seen` what reached this
driver) and the recogniser's answers to them (recognition messages carrying the image's stamp); a
frame without an answer is dropped. Where it was dropped comes from the recogniser's own counters (its
diagnostics, since its start): `skipped` frames never reached its image callback (gaps in the
images' sequence numbers: pushed out of its input queue of one by a newer frame while it worked, by
design, or lost on the way), `received` and `answered` are the frames it took and answered. roscpp's
topic statistics are not used: with them on, roscpp can deadlock a process (a bond heartbeat's publish
and a statistics publish inside a subscription's handling take the same two locks in opposite order),
and the soak then measured nothing. The mean time the recogniser spent per frame comes from its
diagnostics. Latency is answer arrival minus image stamp.
The soak cannot pass while blind: when no camera frame, no answer or no diagnostics report has come
for --stall s, it stops at once, says what stopped (and what still runs), writes its summary with
"passed": false and exits with status 1; `soak.py --check FILE` (make soak) fails on such a summary
or on none. Every --learn_every s it teaches a new label where the recogniser attends; once --max_labels
are held it forgets the oldest after each learn, so that the memory keeps one size after warm-up and
resident memory is compared like with like. Resident memory of the recogniser's manager is read from
/proc (VmRSS, and of it the anonymous part). Prints one line per window and a JSON summary at the end
(also written to --out when given)."""
import argparse
import json
import os
import sys
import threading
import time
import xmlrpc.client

import rosgraph
import rospy
from diagnostic_msgs.msg import DiagnosticArray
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


def check(path):
    """make soak's verdict on a summary: 0 when the soak ran to its end with frames in every window."""
    try:
        with open(path) as f:
            summary = json.load(f)
    except (OSError, ValueError) as e:
        print('soak FAILED: no summary (%s): the soak did not run to its end' % e)
        return 1
    if not summary.get('passed'):
        print('soak FAILED: %s' % summary.get('failure', 'no verdict in the summary'))
        return 1
    print('soak passed: %d windows, %d frames, %d dropped' % (len(summary['windows']), summary['frames'],
                                                              summary['dropped']))
    return 0


def counter(diag, key):
    try:
        return int(diag.get(key, ''))
    except ValueError:
        return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--duration', type=float, default=600)
    ap.add_argument('--window', type=float, default=60)
    ap.add_argument('--learn_every', type=float, default=20)
    ap.add_argument('--max_labels', type=int, default=4)
    ap.add_argument('--warmup', type=float, default=120)
    ap.add_argument('--stall', type=float, default=10.0,
                    help='[s] without a camera frame, an answer or a diagnostics report: the soak fails')
    ap.add_argument('--manager', default='/recognizer_manager')
    ap.add_argument('--out', default='')
    ap.add_argument('--check', default='', help='only judge the summary in this file (exit status)')
    args, _ = ap.parse_known_args(rospy.myargv()[1:])
    if args.check:
        return check(args.check)
    rospy.init_node('soak')
    lock = threading.Lock()
    frames = {}      # stamp -> wall time seen
    seqs = []        # (wall time, camera_info seq)
    answers = {}     # stamp -> latency [s]
    answers_state = {}  # stamp -> state of the answer
    counted_states = {}
    diags = []       # (wall time, {key: value}) of the recogniser's reports
    last = {'frame': None, 'answer': None, 'diag': None}  # wall times

    def on_info(m):
        now = time.time()
        with lock:
            frames[m.header.stamp.to_nsec()] = now
            seqs.append((now, m.header.seq))
            last['frame'] = now

    def on_rec(m):
        now = rospy.Time.now()
        with lock:
            k = m.header.stamp.to_nsec()
            # Kept whether or not the frame's camera_info has been seen yet: the two topics come over
            # separate connections, and an answer may overtake its frame's camera_info here.
            if k not in answers:
                answers[k] = (now - m.header.stamp).to_sec()
                answers_state[k] = m.state
                last['answer'] = time.time()

    def on_diag(m):
        for st in m.status:
            if st.name.endswith('recognizer'):
                with lock:
                    diags.append((time.time(), {kv.key: kv.value for kv in st.values}))
                    last['diag'] = time.time()

    rospy.Subscriber('/camera/camera_info', CameraInfo, on_info, queue_size=100)
    rospy.Subscriber('/diagnostics', DiagnosticArray, on_diag, queue_size=100)
    rospy.Subscriber('/recognizer/recognition', Recognition, on_rec, queue_size=100)
    summary = {'passed': False, 'failure': 'did not start', 'windows': [], 'frames': 0, 'dropped': 0}

    def write(summary):
        print('SOAK SUMMARY ' + json.dumps(summary), flush=True)
        if args.out:
            with open(args.out, 'w') as f:
                json.dump(summary, f, indent=1)

    try:
        rospy.wait_for_service('/recognizer/learn', 60)
    except rospy.ROSException:
        summary['failure'] = 'the recogniser\'s learn service did not come within 60 s'
        write(summary)
        return 1
    learn = rospy.ServiceProxy('/recognizer/learn', Learn)
    forget = rospy.ServiceProxy('/recognizer/forget', Forget)
    deadline = time.time() + 60
    while not rospy.is_shutdown() and time.time() < deadline:
        with lock:
            if len(frames) > 30 and last['diag'] is not None:
                break
        time.sleep(0.1)
    with lock:
        started = len(frames) > 30 and last['diag'] is not None
    if not started:
        summary['failure'] = 'no start within 60 s: %d camera frames, %s diagnostics' % (
            len(frames), 'some' if last['diag'] else 'no')
        write(summary)
        return 1
    pid = node_pid(args.manager)
    t0 = time.time()
    rss_start = rss_kb(pid)
    anon_start = status_kb(pid, 'RssAnon:')
    learned, windows, rss_after_warmup = [], [], None
    next_learn, next_window, k = t0 + 2, t0 + args.window, 0
    win_start = t0
    with lock:
        seq_start = seqs[-1][1]
        diag_start = dict(diags[-1][1])
    rospy.loginfo('soak: %.0f s, windows of %.0f s, recogniser pid %d, RSS %d kB', args.duration,
                  args.window, pid, rss_start)
    n_windows = max(1, int(args.duration // args.window))
    failure = None

    def stalled(now):
        """What stopped, when something has been silent for --stall s (None while all runs)."""
        with lock:
            # an answer not yet seen counts from the start of the measurement
            ages = {k: now - (v if v is not None else t0) for k, v in last.items()}
            d = diags[-1][1] if diags else {}
            n_frames = len(frames)
        alive = 'alive' if os.path.exists('/proc/%d' % pid) else 'gone'
        recv = counter(d, 'images received since start')
        if ages['frame'] > args.stall:
            return ('the camera stopped: no camera frame for %.1f s (%d frames before; the recogniser\'s last '
                    'report %.1f s ago)' % (ages['frame'], n_frames, ages['diag']))
        if ages['diag'] > args.stall:
            return ('the recogniser stopped reporting: no diagnostics for %.1f s, no answer for %.1f s '
                    '(its manager, pid %d, is %s: hung?)' % (ages['diag'], ages['answer'], pid, alive))
        if ages['answer'] > args.stall:
            return ('the recogniser stopped answering: no answer for %.1f s while frames come; it reports %s images '
                    'received since its start, state %s' % (ages['answer'], recv, d.get('state', '?')))
        return None

    while not rospy.is_shutdown() and len(windows) < n_windows:
        now = time.time()
        failure = stalled(now)
        if failure:
            rospy.logerr('soak FAILED: %s', failure)
            break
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
                seq_end = max([q for t, q in seqs if t < next_window], default=seq_start)
                ds = [d for t, d in diags if t < next_window]
                diag_end = dict(ds[-1]) if ds else dict(diag_start)
                fm = [float(d['time per frame [ms]']) for t, d in diags
                      if win_start <= t < next_window and 'time per frame [ms]' in d]
            delta = {}
            for key, name in (('images received since start', 'received'), ('images skipped since start', 'skipped'),
                              ('images answered since start', 'answered_by_recogniser')):
                a, b = counter(diag_start, key), counter(diag_end, key)
                delta[name] = b - a if a is not None and b is not None else None
            w = {'t_end_s': round(next_window - t0), 'published': seq_end - seq_start, 'frames': len(ks),
                 'fps': round(len(ks) / args.window, 2), 'dropped': len(ks) - len(lat)}
            w.update(delta)
            w.update({'node_ms_per_frame': round(sum(fm) / len(fm), 2) if fm else None,
                      'p50_ms': round(pct(lat, 50), 2),
                      'p90_ms': round(pct(lat, 90), 2), 'p99_ms': round(pct(lat, 99), 2),
                      'max_ms': round(max(lat) if lat else float('nan'), 2), 'rss_kb': rss_kb(pid),
                      'rss_anon_kb': status_kb(pid, 'RssAnon:'), 'labels': len(learned)})
            seq_start, diag_start = seq_end, diag_end
            windows.append(w)
            if rss_after_warmup is None and next_window - t0 >= args.warmup:
                rss_after_warmup = w['rss_kb']
            rospy.loginfo('soak window %s', json.dumps(w))
            if w['frames'] == 0:
                failure = 'no camera frame in the window ending at %d s: the camera stopped' % w['t_end_s']
            elif not lat:
                failure = ('the recogniser answered none of %d frames in the window ending at %d s'
                           % (w['frames'], w['t_end_s']))
            if failure:
                rospy.logerr('soak FAILED: %s', failure)
                break
            win_start, next_window = next_window, next_window + args.window
        time.sleep(0.05)
    if failure is None and len(windows) < n_windows:
        failure = 'stopped after %d of %d windows (shut down)' % (len(windows), n_windows)
    alive = os.path.exists('/proc/%d' % pid)
    rss_end = rss_kb(pid) if alive else -1
    anon_end = status_kb(pid, 'RssAnon:') if alive else -1
    total_frames = sum(w['frames'] for w in windows)
    total_dropped = sum(w['dropped'] for w in windows)
    after = [w for w in windows if w['t_end_s'] >= args.warmup]
    summary = {'passed': failure is None, 'failure': failure,
               'duration_s': args.duration, 'frames': total_frames, 'dropped': total_dropped,
               'published': sum(w['published'] for w in windows),
               'skipped': sum(w['skipped'] or 0 for w in windows),
               'warmup_s': args.warmup, 'max_labels': args.max_labels,
               'rss_max_after_warmup_kb': max((w['rss_kb'] for w in after), default=None),
               'rss_anon_start_kb': anon_start, 'rss_anon_after_warmup_kb': after[0]['rss_anon_kb'] if after else None,
               'rss_anon_end_kb': anon_end,
               'rss_anon_slope_after_warmup_kb_per_min': slope_kb_per_min([(w['t_end_s'], w['rss_anon_kb']) for w in after]),
               'rss_slope_after_warmup_kb_per_min': slope_kb_per_min([(w['t_end_s'], w['rss_kb']) for w in after]),
               'rss_start_kb': rss_start, 'rss_after_warmup_kb': rss_after_warmup, 'rss_end_kb': rss_end,
               'rss_growth_after_warmup': round((rss_end - rss_after_warmup) / rss_after_warmup, 4)
               if rss_after_warmup and rss_end > 0 else None,
               'learned_total': k, 'states': {NAMES.get(s, str(s)): n for s, n in sorted(counted_states.items())},
               'windows': windows}
    write(summary)
    return 0 if failure is None else 1


if __name__ == '__main__':
    sys.exit(main())
