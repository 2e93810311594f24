"""What the command-line tests' rospy probes share (overload_probe.py, two_machines_probe.py): the
ok/FAILED lines and their tally, percentiles, and a node that keeps what it hears under one lock,
among it the recogniser's diagnostics."""
import threading
import time

import rospy
from diagnostic_msgs.msg import DiagnosticArray

failures = []


def check(ok, what):
    """Prints 'ok: WHAT' or 'FAILED: WHAT' (then counts it in failures); returns ok."""
    print(('ok: ' if ok else 'FAILED: ') + what, flush=True)
    if not ok:
        failures.append(what)
    return ok


def pct(values, q):
    """The q-th percentile of values (nearest rank); NaN for none."""
    if not values:
        return float('nan')
    v = sorted(values)
    return v[min(len(v) - 1, int(q / 100.0 * len(v)))]


class Probe:
    """A rospy node (signals left to the caller) whose callbacks append (arrival wall time, value)
    to lists under self.lock; self.diag holds the recogniser's diagnostics as (time, {key: value})."""

    def __init__(self, node_name):
        self.lock = threading.Lock()
        self.diag = []
        rospy.init_node(node_name, disable_signals=True)
        rospy.Subscriber('/diagnostics', DiagnosticArray, self.on_diag, queue_size=100)

    def add(self, where, value):
        with self.lock:
            where.append((time.time(), value))

    def on_diag(self, m):
        for st in m.status:
            if st.name.endswith('recognizer'):
                self.add(self.diag, {kv.key: kv.value for kv in st.values})

    def last_diag(self):
        """The recogniser's latest diagnostics ({} before the first)."""
        with self.lock:
            return dict(self.diag[-1][1]) if self.diag else {}
