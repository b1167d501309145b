"""bench/benchutil.py - what the Python benchmark drivers share (bench/daemon, bench/hub,
bench/overload): the session's marker count, the priming length, the topics a normal subscriber
takes, and free loopback TCP ports."""
import socket

MARKERS = 58
PRIME = 480  # untimed frames per stream before a throughput run: one 4-s window at 120 Hz
SUB_TOPICS = ['frame.', 'settled.', 'bands.', 'stats', 'event.', 'stream.']  # all but spectra


def free_port():
    s = socket.socket()
    s.bind(('127.0.0.1', 0))
    p = s.getsockname()[1]
    s.close()
    return p


def ep(port):
    return 'tcp://127.0.0.1:%d' % port
