#!/usr/bin/env node
// Writes a EuRoC/ASL folder (mav0) as a ROS 2 MCAP with @mcap/core (zstd chunks) and CDR from
// @foxglove/rosmsg2-serialization: /imu0 sensor_msgs/msg/Imu, /cam0/image_raw/compressed
// sensor_msgs/msg/CompressedImage carrying the dataset's PNG files as they are.
//   euroc_to_mcap.js MAV0 OUT.mcap
"use strict";
let mcap, rosmsg, MessageWriter, zstd;
try {
  mcap = require("@mcap/core");
  rosmsg = require("@foxglove/rosmsg");
  ({ MessageWriter } = require("@foxglove/rosmsg2-serialization"));
  zstd = require("@foxglove/wasm-zstd");
} catch (e) {
  console.log(`SKIP: npm packages of tests/bags/js missing (${e.message})`);
  process.exit(77);
}
const fs = require("fs");
const path = require("path");

const HEADER = `
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id`;
const IMU = `std_msgs/Header header
geometry_msgs/Quaternion orientation
float64[9] orientation_covariance
geometry_msgs/Vector3 angular_velocity
float64[9] angular_velocity_covariance
geometry_msgs/Vector3 linear_acceleration
float64[9] linear_acceleration_covariance${HEADER}
================================================================================
MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z`;
const COMPRESSED = `std_msgs/Header header
string format
uint8[] data${HEADER}`;

const rows = (file) => fs.readFileSync(file, "utf8").split(/\r?\n/).filter((l) => l && !l.startsWith("#")).map((l) => l.split(","));
const header = (ns, frame) => ({ stamp: { sec: Number(ns / 1000000000n), nanosec: Number(ns % 1000000000n) }, frame_id: frame });

async function main() {
  const [mav0, out] = process.argv.slice(2);
  await zstd.isLoaded;
  const chunks = [];
  const writer = new mcap.McapWriter({
    writable: { position: () => BigInt(chunks.reduce((n, c) => n + c.length, 0)), write: async (b) => { chunks.push(Buffer.from(b)); } },
    chunkSize: 1 << 20, compressChunk: (d) => ({ compression: "zstd", compressedData: zstd.compress(d) }),
  });
  await writer.start({ profile: "ros2", library: "licd tests (@mcap/core)" });
  const imuSchema = await writer.registerSchema({ name: "sensor_msgs/msg/Imu", encoding: "ros2msg", data: Buffer.from(IMU) });
  const camSchema = await writer.registerSchema({ name: "sensor_msgs/msg/CompressedImage", encoding: "ros2msg", data: Buffer.from(COMPRESSED) });
  const imuChannel = await writer.registerChannel({ topic: "/imu0", schemaId: imuSchema, messageEncoding: "cdr", metadata: new Map() });
  const camChannel = await writer.registerChannel({ topic: "/cam0/image_raw/compressed", schemaId: camSchema, messageEncoding: "cdr", metadata: new Map() });
  const imuWriter = new MessageWriter(rosmsg.parse(IMU, { ros2: true }));
  const camWriter = new MessageWriter(rosmsg.parse(COMPRESSED, { ros2: true }));
  const writes = [];
  const cov = new Float64Array(9);
  for (const r of rows(path.join(mav0, "imu0", "data.csv"))) {
    const ns = BigInt(r[0]);
    const v = r.slice(1, 7).map(Number);
    writes.push([ns, 0, imuChannel, imuWriter.writeMessage({ header: header(ns, "imu0"), orientation: { x: 0, y: 0, z: 0, w: 1 },
      orientation_covariance: Float64Array.from([-1, 0, 0, 0, 0, 0, 0, 0, 0]), angular_velocity: { x: v[0], y: v[1], z: v[2] },
      angular_velocity_covariance: cov, linear_acceleration: { x: v[3], y: v[4], z: v[5] }, linear_acceleration_covariance: cov })]);
  }
  for (const r of rows(path.join(mav0, "cam0", "data.csv"))) {
    const file = path.join(mav0, "cam0", "data", r[1].trim());
    if (!fs.existsSync(file)) continue;
    const ns = BigInt(r[0]);
    writes.push([ns, 1, camChannel, camWriter.writeMessage({ header: header(ns, "cam0"), format: "png", data: fs.readFileSync(file) })]);
  }
  writes.sort((a, b) => (a[0] !== b[0] ? (a[0] < b[0] ? -1 : 1) : a[1] - b[1]));
  let sequence = 0;
  for (const [ns, , channelId, data] of writes) await writer.addMessage({ channelId, sequence: sequence++, logTime: ns, publishTime: ns, data });
  await writer.end();
  fs.writeFileSync(out, Buffer.concat(chunks));
}

main().catch((e) => { console.error(e); process.exit(1); });
