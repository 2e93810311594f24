#!/usr/bin/python3
"""The master restart probe: publishes a 128 x 128 mono8 image on /image at 10 Hz and counts
/recognizer/recognition messages, printing "received N" every 0.5 s, until killed."""
import sys
import rospy
from sensor_msgs.msg import Image
from neurodyn.msg import Recognition

count = 0


def on_rec(_):
    global count
    count += 1


rospy.init_node('master_restart_probe', disable_signals=True)
pub = rospy.Publisher('/image', Image, queue_size=2)
rospy.Subscriber('/recognizer/recognition', Recognition, on_rec, queue_size=10)
img = Image(height=128, width=128, encoding='mono8', step=128,
            data=bytes((x * 2) % 256 for x in range(128)) * 128)
import time
n = 0
while True:
    img.header.stamp = rospy.Time.from_sec(time.time())
    pub.publish(img)
    n += 1
    if n % 5 == 0:
        print('received %d' % count, flush=True)
    time.sleep(0.1)
