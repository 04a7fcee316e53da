"""A camera driver's worst day, from Cyclone DDS (PyPI cyclonedds): the load generator of
crates/omniservo-cli/tests/soak.rs (docs/results.md, "The node under load").

    load_peer.py SECONDS HZ[,HZ…] FOLDER

For SECONDS, a camera publishes the frames of FOLDER (frame_*.png, forth and back) on
rt/camera/image_raw at HZ (with several rates, each for an equal part of the run, in turn),
stamped by the clock: every tenth image malformed (its data cut
short), a burst of 2048x1536 images for half a second every 30 s (a driver whose size changed;
shorter than the fail-safe's hold of 1 s, which a burst of unusable images would trip),
a restart (the participant gone for 2 s, then a new one) at 80 % of the run, and a second camera
on the same topic for 5 s at 40 %, stamped from zero. Meanwhile it reads /cmd_vel and the
node's status, and prints one JSON document: what it sent of each kind, the commands it
read, and the node's intake counts once a second.
"""

import json
import os
import sys
import time

from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cyclone_peer import Header, Image, String, Time, Twist, gray_frames, qos, take_all  # noqa: E402
from cyclonedds._clayer import ddspy_write  # noqa: E402


def camera(dp):
    return DataWriter(dp, Topic(dp, "rt/camera/image_raw", Image), qos(False, 2))


def serialized(frame, malformed=False):
    """A frame's message serialized once (Python's serializer takes 40 ms for 1024x768, too
    slow for 60 Hz); `write` patches its stamp."""
    w, h, gray = frame
    data = gray[: len(gray) // 2] if malformed else gray
    ser = Image(Header(Time(sec=0, nanosec=0), "camera"), h, w, "mono8", 0, w, data).serialize()
    return bytearray(ser.ljust((len(ser) + 3) & ~3, b"\0"))


def write(writer, ser, t):
    """`ser` stamped `t` seconds: the header's stamp follows the 4-byte CDR encapsulation."""
    ser[4:8] = int(t).to_bytes(4, "little")
    ser[8:12] = int((t - int(t)) * 1e9).to_bytes(4, "little")
    if ddspy_write(writer._ref, bytes(ser)) < 0:
        raise RuntimeError("write failed")


def sample(t, status):
    return {"t": round(t, 3), "phase": status.get("phase"), "reason_kind": status.get("reason_kind"),
            "intake": status["intake"]}


def main(seconds, rates, folder):
    domain = int(os.environ.get("ROS_DOMAIN_ID", "0"))
    frames = gray_frames(folder, 1)
    frames = frames + frames[-2:0:-1]
    good = [serialized(f) for f in frames]
    bad = [serialized(f, malformed=True) for f in frames]
    big = serialized(gray_frames(folder, 2)[0])
    observer = DomainParticipant(domain)
    twists = DataReader(observer, Topic(observer, "rt/cmd_vel", Twist), qos(True, 1000))
    status = DataReader(observer, Topic(observer, "rt/omniservo/status", String), qos(True, 1000))
    dp = DomainParticipant(domain)
    writer = camera(dp)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and writer.get_matched_subscriptions() == []:
        time.sleep(0.05)
    sent = {"good": 0, "malformed": 0, "big": 0, "second": 0}
    commands, samples, last_sample, k = 0, [], -1.0, 0
    second, second_k, second_start = None, 0, 0.0
    restart = (0.8 * seconds, 0.8 * seconds + 2.0)
    start = time.monotonic()
    next_frame = start
    while True:
        t = time.monotonic() - start
        if t >= seconds:
            break
        if restart[0] <= t < restart[1]:
            if writer is not None:
                del writer
                dp = None  # the driver dies: its participant goes
                writer = None
        elif writer is None:
            dp = DomainParticipant(domain)
            writer = camera(dp)
        if writer is not None:
            in_burst = t >= 15 and (t - 15) % 30 < 0.5
            if in_burst:
                write(writer, big, t)
                sent["big"] += 1
            elif k % 10 == 9:
                write(writer, bad[k % len(bad)], t)
                sent["malformed"] += 1
            else:
                write(writer, good[k % len(good)], t)
                sent["good"] += 1
            k += 1
        in_second = 0.4 * seconds <= t < 0.4 * seconds + 5
        if in_second and second is None:
            second_dp = DomainParticipant(domain)
            second = camera(second_dp)
            second_start = t
        if in_second and (t - second_start) * 10 >= second_k:
            write(second, good[0], second_k / 10.0)
            sent["second"] += 1
            second_k += 1
        commands += len(take_all(twists))
        if t - last_sample >= 1.0:
            got = take_all(status)
            docs = [json.loads(s.data) for s in got]
            with_intake = [d for d in docs if "intake" in d]
            if with_intake:
                samples.append(sample(t, with_intake[-1]))
                last_sample = t
        hz = rates[min(int(t / seconds * len(rates)), len(rates) - 1)]
        next_frame += 1.0 / hz
        time.sleep(max(0.0, next_frame - time.monotonic()))
    time.sleep(1.0)
    commands += len(take_all(twists))
    docs = [json.loads(s.data) for s in take_all(status)]
    with_intake = [d for d in docs if "intake" in d]
    if with_intake:
        samples.append(sample(time.monotonic() - start, with_intake[-1]))
    print(json.dumps({"sent": sent, "commands": commands, "samples": samples}))


if __name__ == "__main__":
    main(float(sys.argv[1]), [float(r) for r in sys.argv[2].split(",")], sys.argv[3])
