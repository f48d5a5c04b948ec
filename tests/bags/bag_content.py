"""The messages the bag tests write, shared by the ROS 1 writer (rosbag) and checked by the C++
tests through the JSON description each writer emits. Deterministic (fixed seed)."""
import io
import json
import math
import random
import struct

T0_NS = 1_403_715_273_262_142_976  # a EuRoC-like epoch stamp
IMU_PERIOD_NS = 5_000_000
IMAGE_PERIOD_NS = 50_000_000


def imu_samples(rng, count=40):
    out = []
    for i in range(count):
        out.append({
            "stamp_ns": T0_NS + i * IMU_PERIOD_NS,
            "w": [rng.uniform(-1, 1) for _ in range(3)],
            "a": [rng.uniform(-12, 12) for _ in range(3)],
        })
    return out


def gray_pixels(rng, width, height):
    return [rng.randrange(256) for _ in range(width * height)]


def png_bytes(pixels, width, height, fmt):
    from PIL import Image
    image = Image.frombytes("L", (width, height), bytes(pixels))
    buffer = io.BytesIO()
    image.save(buffer, format=fmt, quality=95) if fmt == "JPEG" else image.save(buffer, format=fmt)
    return buffer.getvalue()


def vlp16_packet(packet_index, timestamp_us):
    """A VLP-16 strongest-return data packet (VLP-16 manual, appendix B) at 600 rpm."""
    out = bytearray()
    for block in range(12):
        azimuth = (packet_index * 12 + block) * 40 % 36000  # 0.4 deg per block
        out += struct.pack("<HH", 0xEEFF, azimuth)
        for channel in range(32):
            distance = 2000 + (packet_index * 7 + block * 3 + channel) % 1500  # 2 mm units: 4-7 m
            out += struct.pack("<HB", distance, 10 + channel)
    out += struct.pack("<IBB", timestamp_us, 0x37, 0x22)
    assert len(out) == 1206
    return bytes(out)


def velodyne_scans(scans=3, packets_per_scan=76):
    out = []
    index = 0
    for s in range(scans):
        packets = []
        for _ in range(packets_per_scan):
            stamp_ns = T0_NS + index * 1_327_104
            packets.append({"stamp_ns": stamp_ns, "data": vlp16_packet(index, (stamp_ns // 1000) % 3_600_000_000)})
            index += 1
        out.append({"stamp_ns": packets[-1]["stamp_ns"], "packets": packets})
    return out


def cloud_points(rng, count):
    points = []
    for i in range(count):
        r = rng.uniform(2, 20)
        az = rng.uniform(-math.pi, math.pi)
        points.append({"x": r * math.cos(az), "y": r * math.sin(az), "z": rng.uniform(-1, 1),
                       "intensity": float(rng.randrange(100)), "ring": rng.randrange(16),
                       "time": rng.uniform(0.0, 0.09)})
    return points


def describe(path, content):
    """Writes the JSON description (bytes as lists) the C++ test compares with."""
    def plain(v):
        if isinstance(v, (bytes, bytearray)):
            return v.hex()
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items()}
        if isinstance(v, list):
            return [plain(x) for x in v]
        return v
    with open(path, "w") as f:
        json.dump(plain(content), f)
