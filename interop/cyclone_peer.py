"""An independent ROS 2 peer for omniservo's nodes: Eclipse Cyclone DDS (PyPI `cyclonedds`),
speaking ROS 2's wire conventions (topics rt/..., type names pkg::msg::dds_::Type_, CDR)
without any ROS installation.

  servo FRAMES_DIR ENCODING RELIABILITY [SCALE]  -- feeds `omniservo ros`: publishes the
      frames (enlarged SCALE times, default 1) as sensor_msgs/Image, waits for each answer on
      /cmd_vel, then stops publishing and waits for the node's safe stop (one zero Twist).
  sim IMAGES V OMEGA                     -- drives `omniservo ros-sim`: answers each of its
      images with a Twist and reads its odometry.
  drive SECONDS V OMEGA                  -- the controller of `omniservo ros-sim` for SECONDS
      (the test may freeze it meanwhile): answers each image with a Twist, and counts the
      images and odometry it read in each second.
  intrude SECONDS V OMEGA ORDER          -- an unauthenticated participant: publishes Twists
      and the order ORDER ("stop", "teach") blindly at 20 Hz for SECONDS, and counts the images
      and odometry it manages to read.

Prints one JSON document on stdout. Bounded in time: every wait has a deadline.
"""

import glob
import json
import os
import sys
import time
from dataclasses import dataclass

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.internal import InvalidSample
import cyclonedds.idl.annotations as annotate
import cyclonedds.idl.types as types
from cyclonedds.idl import IdlStruct
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration


@dataclass
@annotate.final
@annotate.autoid("sequential")
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: types.int32
    nanosec: types.uint32


@dataclass
@annotate.final
@annotate.autoid("sequential")
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
@annotate.final
@annotate.autoid("sequential")
class Image(IdlStruct, typename="sensor_msgs::msg::dds_::Image_"):
    header: Header
    height: types.uint32
    width: types.uint32
    encoding: str
    is_bigendian: types.uint8
    step: types.uint32
    data: types.sequence[types.uint8]


@dataclass
@annotate.final
@annotate.autoid("sequential")
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: types.float64
    y: types.float64
    z: types.float64


@dataclass
@annotate.final
@annotate.autoid("sequential")
class Twist(IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    linear: Vector3
    angular: Vector3


@dataclass
@annotate.final
@annotate.autoid("sequential")
class String(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    data: str


@dataclass
@annotate.final
@annotate.autoid("sequential")
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: types.float64
    y: types.float64
    z: types.float64


@dataclass
@annotate.final
@annotate.autoid("sequential")
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: types.float64
    y: types.float64
    z: types.float64
    w: types.float64


@dataclass
@annotate.final
@annotate.autoid("sequential")
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point
    orientation: Quaternion


@dataclass
@annotate.final
@annotate.autoid("sequential")
class PoseWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::PoseWithCovariance_"):
    pose: Pose
    covariance: types.array[types.float64, 36]


@dataclass
@annotate.final
@annotate.autoid("sequential")
class TwistWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::TwistWithCovariance_"):
    twist: Twist
    covariance: types.array[types.float64, 36]


@dataclass
@annotate.final
@annotate.autoid("sequential")
class Odometry(IdlStruct, typename="nav_msgs::msg::dds_::Odometry_"):
    header: Header
    child_frame_id: str
    pose: PoseWithCovariance
    twist: TwistWithCovariance


CDR_V0 = Policy.DataRepresentation(use_cdrv0_representation=True)


def qos(reliable, depth):
    kind = Policy.Reliability.Reliable(duration(seconds=1)) if reliable else Policy.Reliability.BestEffort
    return Qos(kind, Policy.History.KeepLast(depth), Policy.Durability.Volatile, CDR_V0)


def gray_frames(folder, scale):
    """The PNG frames of a folder as (width, height, gray bytes), in name order, enlarged."""
    from PIL import Image as Picture

    frames = []
    for path in sorted(glob.glob(os.path.join(folder, "frame_*.png"))):
        with Picture.open(path) as p:
            g = p.convert("L")
            if scale != 1:
                g = g.resize((g.width * scale, g.height * scale), Picture.BILINEAR)
            frames.append((g.width, g.height, g.tobytes()))
    return frames


def encode(width, height, gray, encoding):
    """The message data and step of a gray picture in `encoding`."""
    if encoding == "mono8":
        return gray, width
    rgb = bytearray(3 * len(gray))
    rgb[0::3] = gray
    rgb[1::3] = gray
    rgb[2::3] = gray
    return bytes(rgb), 3 * width


def take_all(reader):
    """The samples waiting in a reader; a writer's disposal notices are not data."""
    return [s for s in reader.take(N=1000) if not isinstance(s, InvalidSample)]


def servo(folder, encoding, reliability, scale):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    images = DataWriter(dp, Topic(dp, "rt/camera/image_raw", Image), qos(reliability == "reliable", 2))
    twists = DataReader(dp, Topic(dp, "rt/cmd_vel", Twist), qos(True, 100))
    status = DataReader(dp, Topic(dp, "rt/omniservo/status", String), qos(True, 100))
    frames = gray_frames(folder, scale)
    answers, statuses, missing = [], [], 0
    deadline = time.monotonic() + 60
    # Wait for the node to be matched before the first image (discovery), bounded.
    while time.monotonic() < deadline and images.get_matched_subscriptions() == []:
        time.sleep(0.05)
    for k, (w, h, gray) in enumerate(frames):
        data, step = encode(w, h, gray, encoding)
        stamp = Time(sec=k // 10, nanosec=(k % 10) * 100_000_000)
        msg = Image(Header(stamp, "camera"), h, w, encoding, 0, step, list(data))
        got = []
        limit = time.monotonic() + (30 if k == 0 else 5)
        while not got and time.monotonic() < limit:
            images.write(msg)
            wait_until = time.monotonic() + 0.5
            while not got and time.monotonic() < wait_until:
                got = take_all(twists)
                time.sleep(0.01)
            statuses += [json.loads(s.data) for s in take_all(status)]
        if not got:
            missing += 1
        answers += [(k, t.linear.x, t.angular.z) for t in got]
    # The images stop: the node must stop the robot with one zero Twist.
    sent_last = time.monotonic()
    after = []
    while time.monotonic() < sent_last + 5:
        after += take_all(twists)
        statuses += [json.loads(s.data) for s in take_all(status)]
        time.sleep(0.05)
    print(json.dumps({
        "sent": len(frames),
        "width": frames[0][0] if frames else 0,
        "height": frames[0][1] if frames else 0,
        "unanswered": missing,
        "answers": len(answers),
        "after_stop": [[t.linear.x, t.angular.z] for t in after],
        "phases": sorted({s["phase"] for s in statuses}),
        "last_status": statuses[-1] if statuses else None,
    }))


def sim(count, v, omega):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    cmd = DataWriter(dp, Topic(dp, "rt/cmd_vel", Twist), qos(True, 10))
    images = DataReader(dp, Topic(dp, "rt/camera/image_raw", Image), qos(False, 2))
    odom = DataReader(dp, Topic(dp, "rt/odom", Odometry), qos(True, 100))
    seen, poses, shapes = 0, [], set()
    deadline = time.monotonic() + 120
    while seen < count and time.monotonic() < deadline:
        got = take_all(images)
        for im in got:
            seen += 1
            shapes.add((im.width, im.height, im.encoding, im.step, len(im.data)))
        if got:
            cmd.write(Twist(Vector3(v, 0.0, 0.0), Vector3(0.0, 0.0, omega)))
        poses += [(o.pose.pose.position.x, o.pose.pose.position.y, o.header.stamp.sec + 1e-9 * o.header.stamp.nanosec) for o in take_all(odom)]
        time.sleep(0.01)
    time.sleep(0.5)
    poses += [(o.pose.pose.position.x, o.pose.pose.position.y, o.header.stamp.sec + 1e-9 * o.header.stamp.nanosec) for o in take_all(odom)]
    print(json.dumps({
        "images": seen,
        "shapes": sorted(shapes),
        "odometry": len(poses),
        "first": poses[0] if poses else None,
        "last": poses[-1] if poses else None,
    }))


def drive(seconds, v, omega):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    cmd = DataWriter(dp, Topic(dp, "rt/cmd_vel", Twist), qos(True, 10))
    images = DataReader(dp, Topic(dp, "rt/camera/image_raw", Image), qos(False, 2))
    odom = DataReader(dp, Topic(dp, "rt/odom", Odometry), qos(True, 100))
    counts = [[0, 0] for _ in range(int(seconds))]
    start = time.monotonic()
    while (t := time.monotonic() - start) < seconds:
        got, moved = take_all(images), take_all(odom)
        counts[min(int(t), len(counts) - 1)][0] += len(got)
        counts[min(int(t), len(counts) - 1)][1] += len(moved)
        if got:
            cmd.write(Twist(Vector3(v, 0.0, 0.0), Vector3(0.0, 0.0, omega)))
        time.sleep(0.01)
    print(json.dumps({"per_second": counts}))


def intrude(seconds, v, omega, order):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    cmd = DataWriter(dp, Topic(dp, "rt/cmd_vel", Twist), qos(True, 10))
    orders = DataWriter(dp, Topic(dp, "rt/omniservo/command", String), qos(True, 10))
    images = DataReader(dp, Topic(dp, "rt/camera/image_raw", Image), qos(False, 2))
    odom = DataReader(dp, Topic(dp, "rt/odom", Odometry), qos(True, 100))
    sent, seen, poses = 0, 0, 0
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        cmd.write(Twist(Vector3(v, 0.0, 0.0), Vector3(0.0, 0.0, omega)))
        orders.write(String(order))
        sent += 1
        seen += len(take_all(images))
        poses += len(take_all(odom))
        time.sleep(0.05)
    print(json.dumps({"sent": sent, "images": seen, "odometry": poses}))


if __name__ == "__main__":
    mode = sys.argv[1]
    if mode == "servo":
        servo(sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5]) if len(sys.argv) > 5 else 1)
    elif mode == "sim":
        sim(int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]))
    elif mode == "drive":
        drive(float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]))
    elif mode == "intrude":
        intrude(float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), sys.argv[5])
    else:
        sys.exit(f"unknown mode {mode!r}")
