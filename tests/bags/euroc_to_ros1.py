#!/usr/bin/python3
"""Writes a EuRoC/ASL folder (mav0: imu0/data.csv, cam0/data.csv + PNGs) as a ROS 1 bag with
Debian's python3-rosbag: /imu0 sensor_msgs/Imu, /cam0/image_raw sensor_msgs/Image (mono8,
pixels decoded by PIL), each received at its stamp, lz4 chunks.
  euroc_to_ros1.py MAV0 OUT.bag"""
import csv
import os
import sys

try:
    import genpy
    import rosbag
    from PIL import Image as PilImage
    from sensor_msgs.msg import Image, Imu
except ImportError as e:
    print(f"SKIP: python3-rosbag / python3-sensor-msgs / python3-pil missing ({e})")
    sys.exit(77)


def rows(path):
    with open(path) as f:
        for row in csv.reader(f):
            if row and not row[0].startswith("#"):
                yield row


def stamp(ns):
    return genpy.Time(ns // 1_000_000_000, ns % 1_000_000_000)


def main():
    mav0, out = sys.argv[1], sys.argv[2]
    writes = []
    for row in rows(os.path.join(mav0, "imu0", "data.csv")):
        ns = int(row[0])
        m = Imu()
        m.header.stamp, m.header.frame_id = stamp(ns), "imu0"
        m.orientation_covariance[0] = -1  # no orientation (REP 145)
        m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = (float(v) for v in row[1:4])
        m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = (float(v) for v in row[4:7])
        writes.append((ns, 0, "/imu0", m))
    for row in rows(os.path.join(mav0, "cam0", "data.csv")):
        ns = int(row[0])
        path = os.path.join(mav0, "cam0", "data", row[1].strip())
        if not os.path.exists(path):
            continue
        pixels = PilImage.open(path).convert("L")
        m = Image()
        m.header.stamp, m.header.frame_id = stamp(ns), "cam0"
        m.width, m.height = pixels.size
        m.encoding, m.step, m.data = "mono8", m.width, pixels.tobytes()
        writes.append((ns, 1, "/cam0/image_raw", m))
    writes.sort(key=lambda w: (w[0], w[1]))
    with rosbag.Bag(out, "w", compression="lz4") as bag:
        for ns, _, topic, m in writes:
            bag.write(topic, m, t=stamp(ns))


if __name__ == "__main__":
    main()
