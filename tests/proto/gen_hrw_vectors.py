#!/usr/bin/python3
"""tests/proto/gen_hrw_vectors.py - the reference for proto/hrw.c, written from proto/PROTOCOL.md
"Several daemons" alone: FNV-1a 64, the splitmix64 finaliser, the weight of (endpoint, stream)
and the pick. Prints the C table test_hrw.c holds (run it again after any change to the rule --
which must never happen: feeders in the field follow it)."""
M = (1 << 64) - 1


def fnv1a64(data, h=0xcbf29ce484222325):
    for b in data:
        h = ((h ^ b) * 0x100000001b3) & M
    return h


def mix64(z):
    z ^= z >> 30
    z = (z * 0xbf58476d1ce4e5b9) & M
    z ^= z >> 27
    z = (z * 0x94d049bb133111eb) & M
    z ^= z >> 31
    return z


def score(node, key):
    return mix64(fnv1a64(node.encode() + b"\0" + key.encode()))


def pick(nodes, key):
    best = 0
    for i, n in enumerate(nodes):
        if score(n, key) > score(nodes[best], key):
            best = i
    return best


NODES = ["tcp://10.0.0.1:5570", "tcp://10.0.0.2:5570", "tcp://10.0.0.3:5570"]
if __name__ == "__main__":
    print("/* fnv1a64 */")
    for s in ["", "a", "foobar", "rec"]:
        print('{ "%s", 0x%016xULL },' % (s, fnv1a64(s.encode())))
    print("/* score */")
    for n, k in [("tcp://127.0.0.1:5570", "s1"), ("ipc:///run/mocapd/ingest", "signer"), ("", "")]:
        print('{ "%s", "%s", 0x%016xULL },' % (n, k, score(n, k)))
    print("/* pick over NODES */")
    for k in ["s1", "s2", "signer", "room1-cam", "RightHand", "a", "b", "c"]:
        print('{ "%s", %d },' % (k, pick(NODES, k)))
