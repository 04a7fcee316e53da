"""An independent reader and writer of ROS 2 bags for the tests of `omniservo replay` and
`omniservo ros --record` (crates/omniservo-cli/tests/bags.rs): PyPI `rosbags`, which
implements rosbag2's MCAP and SQLite storages and CDR without ROS.

  inspect BAG            JSON on stdout: each topic's type, count and QoS; the image stamps,
                         the Twists and the odometry, decoded by rosbags' own CDR.
  rewrite BAG OUT TOPIC  the images of TOPIC (and /odom) of BAG rewritten by rosbags as six
                         rosbag2 folders under OUT: {mcap,db3} x {raw,png,jpeg}.
  bad OUT TOPIC          bags that must be refused: a Twist on the image topic, an image
                         topic without messages, an image in an unknown encoding.
"""

import io
import json
import sys
from pathlib import Path

import numpy as np
from PIL import Image as PilImage
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

TS = get_typestore(Stores.ROS2_HUMBLE)
T = TS.types
IMAGE = "sensor_msgs/msg/Image"
COMPRESSED = "sensor_msgs/msg/CompressedImage"


def stamp_s(header):
    return header.stamp.sec + 1e-9 * header.stamp.nanosec


def inspect(bag):
    topics, stamps, twists, odometry = {}, [], [], []
    with Reader(Path(bag)) as reader:
        for name, info in reader.topics.items():
            conns = [c for c in reader.connections if c.topic == name]
            qos = [getattr(c.ext, "offered_qos_profiles", None) for c in conns]
            topics[name] = {"type": info.msgtype, "count": info.msgcount, "qos": qos}
        for conn, _, raw in reader.messages():
            msg = TS.deserialize_cdr(raw, conn.msgtype)
            if conn.msgtype == IMAGE and conn.topic != "/omniservo/target":
                stamps.append(stamp_s(msg.header))
            elif conn.msgtype == "geometry_msgs/msg/Twist":
                twists.append([msg.linear.x, msg.angular.z])
            elif conn.msgtype == "nav_msgs/msg/Odometry":
                p = msg.pose.pose.position
                odometry.append([stamp_s(msg.header), p.x, p.y])
    print(json.dumps({"topics": topics, "image_stamps": stamps, "twists": twists,
                      "odometry": odometry}, default=str))


def read_images(bag, topic):
    """(log time, Image message) of the image topic and (log time, raw, type) of /odom."""
    images, odom = [], []
    with Reader(Path(bag)) as reader:
        for conn, t, raw in reader.messages():
            if conn.topic == topic:
                images.append((t, TS.deserialize_cdr(raw, conn.msgtype)))
            elif conn.topic == "/odom":
                odom.append((t, raw, conn.msgtype))
    return images, odom


def compressed(msg, fmt):
    pixels = np.asarray(msg.data, dtype=np.uint8).reshape(msg.height, msg.step)[:, : msg.width]
    buf = io.BytesIO()
    if fmt == "png":
        PilImage.fromarray(pixels, "L").save(buf, format="PNG")
    else:
        PilImage.fromarray(pixels, "L").save(buf, format="JPEG", quality=95)
    return T[COMPRESSED](header=msg.header, format=fmt,
                         data=np.frombuffer(buf.getvalue(), dtype=np.uint8))


def rewrite(bag, out, topic):
    images, odom = read_images(bag, topic)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for storage, plugin in (("mcap", StoragePlugin.MCAP), ("db3", StoragePlugin.SQLITE3)):
        for kind in ("raw", "png", "jpeg"):
            with Writer(out / f"{storage}-{kind}", version=9, storage_plugin=plugin) as w:
                msgtype = IMAGE if kind == "raw" else COMPRESSED
                conn = w.add_connection(topic, msgtype, typestore=TS)
                oconn = w.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=TS)
                # Log time order, as a recorder writes: the images and odometry interleaved.
                rows = [(t, "i", m) for t, m in images] + [(t, "o", r) for t, r, _ in odom]
                for t, what, m in sorted(rows, key=lambda r: (r[0], r[1])):
                    if what == "o":
                        w.write(oconn, t, m)
                        continue
                    msg = m if kind == "raw" else compressed(m, kind)
                    w.write(conn, t, TS.serialize_cdr(msg, msgtype))
    print(json.dumps({"images": len(images), "odometry": len(odom)}))


def image(sec, encoding="mono8", w=8, h=4):
    header = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=0),
                                      frame_id="camera")
    return T[IMAGE](header=header, height=h, width=w, encoding=encoding, is_bigendian=0,
                    step=w, data=np.zeros(w * h, dtype=np.uint8))


def bad(out, topic):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with Writer(out / "wrong-type", version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection(topic, "geometry_msgs/msg/Twist", typestore=TS)
        twist = T["geometry_msgs/msg/Twist"](linear=T["geometry_msgs/msg/Vector3"](x=0.1, y=0.0, z=0.0),
                                             angular=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0))
        w.write(conn, 1, TS.serialize_cdr(twist, conn.msgtype))
    with Writer(out / "empty-topic", version=9, storage_plugin=StoragePlugin.SQLITE3) as w:
        w.add_connection(topic, IMAGE, typestore=TS)
        other = w.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=TS)
        w.write(other, 1, TS.serialize_cdr(T["nav_msgs/msg/Odometry"](
            header=image(0).header, child_frame_id="base_link",
            pose=T["geometry_msgs/msg/PoseWithCovariance"](
                pose=T["geometry_msgs/msg/Pose"](
                    position=T["geometry_msgs/msg/Point"](x=0.0, y=0.0, z=0.0),
                    orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)),
                covariance=np.zeros(36)),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](
                twist=T["geometry_msgs/msg/Twist"](linear=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
                                                   angular=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)),
                covariance=np.zeros(36))), "nav_msgs/msg/Odometry"))
    with Writer(out / "unknown-encoding", version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection(topic, IMAGE, typestore=TS)
        w.write(conn, 1, TS.serialize_cdr(image(1, "yuv422"), IMAGE))
    print(json.dumps({"written": ["wrong-type", "empty-topic", "unknown-encoding"]}))


if __name__ == "__main__":
    mode = sys.argv[1]
    if mode == "inspect":
        inspect(sys.argv[2])
    elif mode == "rewrite":
        rewrite(sys.argv[2], sys.argv[3], sys.argv[4])
    elif mode == "bad":
        bad(sys.argv[2], sys.argv[3])
    else:
        sys.exit(f"unknown mode {mode!r}")
