"""A packet capture on one interface (Linux AF_PACKET, root), standard library only: every
frame's bytes, concatenated, for the test that looks for plaintext on the wire.

  capture.py IFACE SECONDS OUT
"""

import socket
import sys
import time

ETH_P_ALL = 3


def main(iface, seconds, out):
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(ETH_P_ALL))
    s.bind((iface, 0))
    s.settimeout(0.2)
    frames, size = 0, 0
    deadline = time.monotonic() + seconds
    with open(out, "wb") as f:
        while time.monotonic() < deadline:
            try:
                frame = s.recv(1 << 17)
            except socket.timeout:
                continue
            f.write(frame)
            frames += 1
            size += len(frame)
    print(f'{{"frames": {frames}, "bytes": {size}}}')


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]), sys.argv[3])
