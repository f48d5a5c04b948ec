#!/usr/bin/env node
// Writes an MCAP file with the reference implementation (@mcap/core) and CDR messages from
// @foxglove/rosmsg2-serialization (little endian) and @foxglove/cdr (big endian), plus a JSON
// description of every message (same schema as ../bag_content.py).
//   write_mcap.js OUT.mcap none|zstd|lz4 OUT.json [--no-summary] [--unchunked] [--messages-out=FILE]
"use strict";
let mcap, rosmsg, MessageWriter, cdr, zstd, lz4, crc;
try {
  mcap = require("@mcap/core");
  rosmsg = require("@foxglove/rosmsg");
  ({ MessageWriter } = require("@foxglove/rosmsg2-serialization"));
  cdr = require("@foxglove/cdr");
  zstd = require("@foxglove/wasm-zstd");
  lz4 = require("lz4js");
  crc = require("@foxglove/crc");
} catch (e) {
  console.log(`SKIP: npm packages of tests/bags/js missing (${e.message}); scripts/install-deps.sh installs them`);
  process.exit(77);
}
const fs = require("fs");
const zlib = require("zlib");

const HEADER = `
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id`;
const DEFS = {
  "sensor_msgs/msg/Imu": `std_msgs/Header header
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
float64 z`,
  "sensor_msgs/msg/Image": `std_msgs/Header header
uint32 height
uint32 width
string encoding
uint8 is_bigendian
uint32 step
uint8[] data${HEADER}`,
  "sensor_msgs/msg/CompressedImage": `std_msgs/Header header
string format
uint8[] data${HEADER}`,
  "sensor_msgs/msg/PointCloud2": `std_msgs/Header header
uint32 height
uint32 width
sensor_msgs/PointField[] fields
bool is_bigendian
uint32 point_step
uint32 row_step
uint8[] data
bool is_dense${HEADER}
================================================================================
MSG: sensor_msgs/PointField
string name
uint32 offset
uint8 datatype
uint32 count`,
  "velodyne_msgs/msg/VelodyneScan": `std_msgs/Header header
velodyne_msgs/VelodynePacket[] packets${HEADER}
================================================================================
MSG: velodyne_msgs/VelodynePacket
builtin_interfaces/Time stamp
uint8[1206] data`,
};

// Deterministic content (xorshift32).
let state = 13;
function rand() {
  state ^= state << 13; state >>>= 0;
  state ^= state >>> 17;
  state ^= state << 5; state >>>= 0;
  return state / 4294967296;
}
const uniform = (a, b) => a + (b - a) * rand();
const byte = () => Math.floor(rand() * 256);

const T0 = 1403715273262142976n;
const time = (ns) => ({ sec: Number(ns / 1000000000n), nanosec: Number(ns % 1000000000n) });
const header = (ns, frame) => ({ stamp: time(ns), frame_id: frame });
const hex = (bytes) => Buffer.from(bytes).toString("hex");

function pngBytes(gray, width, height) {
  const rows = Buffer.alloc((width + 1) * height);
  for (let v = 0; v < height; v++) {
    rows[v * (width + 1)] = 0;  // filter: none
    for (let u = 0; u < width; u++) rows[v * (width + 1) + 1 + u] = gray[v * width + u];
  }
  const chunk = (type, data) => {
    const length = Buffer.alloc(4);
    length.writeUInt32BE(data.length);
    const body = Buffer.concat([Buffer.from(type, "ascii"), data]);
    const sum = Buffer.alloc(4);
    sum.writeUInt32BE(crc.crc32(body) >>> 0);
    return Buffer.concat([length, body, sum]);
  };
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(width, 0);
  ihdr.writeUInt32BE(height, 4);
  ihdr[8] = 8; ihdr[9] = 0; ihdr[10] = 0; ihdr[11] = 0; ihdr[12] = 0;  // 8-bit gray
  return Buffer.concat([Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]), chunk("IHDR", ihdr),
                        chunk("IDAT", zlib.deflateSync(rows)), chunk("IEND", Buffer.alloc(0))]);
}

function vlp16Packet(index, timestampUs) {
  const out = Buffer.alloc(1206);
  let at = 0;
  for (let block = 0; block < 12; block++) {
    out.writeUInt16LE(0xeeff, at); out.writeUInt16LE(((index * 12 + block) * 40) % 36000, at + 2); at += 4;
    for (let channel = 0; channel < 32; channel++) {
      out.writeUInt16LE(2000 + ((index * 7 + block * 3 + channel) % 1500), at); out[at + 2] = 10 + channel; at += 3;
    }
  }
  out.writeUInt32LE(timestampUs, at); out[at + 4] = 0x37; out[at + 5] = 0x22;
  return out;
}

// Big-endian IMU through @foxglove/cdr's writer, field by field (XCDR1 alignment).
function imuBigEndian(msg) {
  const w = new cdr.CdrWriter({ kind: cdr.EncapsulationKind.CDR_BE });
  w.int32(msg.header.stamp.sec); w.uint32(msg.header.stamp.nanosec); w.string(msg.header.frame_id);
  for (const v of [0, 0, 0, 1]) w.float64(v);
  for (const vec of [msg.angular_velocity, msg.linear_acceleration]) {
    for (let i = 0; i < 9; i++) w.float64(0);
    w.float64(vec.x); w.float64(vec.y); w.float64(vec.z);
  }
  for (let i = 0; i < 9; i++) w.float64(0);
  return w.data;
}

async function main() {
  const [out, compression, description, ...flags] = process.argv.slice(2);
  const noSummary = flags.includes("--no-summary");
  await zstd.isLoaded;
  const compressChunk = compression === "zstd" ? (d) => ({ compression: "zstd", compressedData: zstd.compress(d) })
                      : compression === "lz4" ? (d) => ({ compression: "lz4", compressedData: lz4.compress(d) })
                      : undefined;
  const chunks = [];
  const writer = new mcap.McapWriter({
    writable: { position: () => BigInt(chunks.reduce((n, c) => n + c.length, 0)), write: async (b) => { chunks.push(Buffer.from(b)); } },
    useChunks: !flags.includes("--unchunked"), chunkSize: 64 * 1024, compressChunk,
    useStatistics: !noSummary, useSummaryOffsets: !noSummary, repeatSchemas: !noSummary, repeatChannels: !noSummary,
    useChunkIndex: !noSummary, useMessageIndex: !noSummary,
  });
  await writer.start({ profile: "ros2", library: "licd tests (@mcap/core)" });
  const serializers = {};
  const channels = {};
  async function channel(topic, type, encoding = "cdr") {
    if (!serializers[type]) serializers[type] = new MessageWriter(rosmsg.parse(DEFS[type], { ros2: true }));
    const schemaId = await writer.registerSchema({ name: type, encoding: "ros2msg", data: Buffer.from(DEFS[type]) });
    channels[topic] = { type, id: await writer.registerChannel({ topic, schemaId, messageEncoding: encoding, metadata: new Map() }) };
  }
  const writes = [];  // [receive ns, topic, bytes]
  const content = { topics: {} };
  const put = (t, topic, bytes) => writes.push([t, topic, bytes]);
  const ser = (topic, msg) => serializers[channels[topic].type].writeMessage(msg);

  await channel("/imu/data", "sensor_msgs/msg/Imu");
  await channel("/imu/data_be", "sensor_msgs/msg/Imu");
  await channel("/imu/json", "sensor_msgs/msg/Imu", "json");
  content.topics["/imu/data"] = []; content.topics["/imu/data_be"] = [];
  for (let i = 0; i < 40; i++) {
    const ns = T0 + BigInt(i) * 5000000n;
    const w = [uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)];
    const a = [uniform(-12, 12), uniform(-12, 12), uniform(-12, 12)];
    const msg = { header: header(ns, "imu"), orientation: { x: 0, y: 0, z: 0, w: 1 }, orientation_covariance: new Float64Array(9),
                  angular_velocity: { x: w[0], y: w[1], z: w[2] }, angular_velocity_covariance: new Float64Array(9),
                  linear_acceleration: { x: a[0], y: a[1], z: a[2] }, linear_acceleration_covariance: new Float64Array(9) };
    put(ns + 300000n, "/imu/data", ser("/imu/data", msg));
    put(ns + 300000n, "/imu/data_be", imuBigEndian(msg));
    put(ns + 300000n, "/imu/json", Buffer.from(JSON.stringify(msg)));
    content.topics["/imu/data"].push({ stamp_ns: ns, w, a });
    content.topics["/imu/data_be"].push({ stamp_ns: ns, w, a });
  }

  const width = 40, height = 30;
  await channel("/cam0/image_raw", "sensor_msgs/msg/Image");
  await channel("/cam0/image_rgb8", "sensor_msgs/msg/Image");
  await channel("/cam0/image_mono16", "sensor_msgs/msg/Image");
  await channel("/cam0/image_raw/compressed_png", "sensor_msgs/msg/CompressedImage");
  for (const t of ["/cam0/image_raw", "/cam0/image_rgb8", "/cam0/image_mono16", "/cam0/image_raw/compressed_png"]) content.topics[t] = [];
  for (let i = 0; i < 3; i++) {
    const ns = T0 + 2000000n + BigInt(i) * 50000000n;
    const gray = Array.from({ length: width * height }, byte);
    const step = width + 8;
    const padded = new Uint8Array(step * height);
    for (let v = 0; v < height; v++) padded.set(gray.slice(v * width, (v + 1) * width), v * step);
    put(ns + 1000000n, "/cam0/image_raw", ser("/cam0/image_raw", { header: header(ns, "cam0"), height, width, encoding: "mono8", is_bigendian: 0, step, data: padded }));
    content.topics["/cam0/image_raw"].push({ stamp_ns: ns, width, height, gray });
    const rgb = Array.from({ length: width * height * 3 }, byte);
    put(ns + 1000000n, "/cam0/image_rgb8", ser("/cam0/image_rgb8", { header: header(ns, "cam0"), height, width, encoding: "rgb8", is_bigendian: 0, step: width * 3, data: Uint8Array.from(rgb) }));
    content.topics["/cam0/image_rgb8"].push({ stamp_ns: ns, width, height, interleaved: rgb });
    const wide = Array.from({ length: width * height }, () => Math.floor(rand() * 65536));
    const le16 = Buffer.alloc(width * height * 2);
    wide.forEach((v, k) => le16.writeUInt16LE(v, 2 * k));
    put(ns + 1000000n, "/cam0/image_mono16", ser("/cam0/image_mono16", { header: header(ns, "cam0"), height, width, encoding: "mono16", is_bigendian: 0, step: width * 2, data: le16 }));
    content.topics["/cam0/image_mono16"].push({ stamp_ns: ns, width, height, gray: wide.map((v) => v >> 8) });
    put(ns + 1000000n, "/cam0/image_raw/compressed_png", ser("/cam0/image_raw/compressed_png", { header: header(ns, "cam0"), format: "png", data: pngBytes(gray, width, height) }));
    content.topics["/cam0/image_raw/compressed_png"].push({ stamp_ns: ns, width, height, gray });
  }

  await channel("/velodyne_packets", "velodyne_msgs/msg/VelodyneScan");
  content.topics["/velodyne_packets"] = [];
  let index = 0;
  for (let s = 0; s < 3; s++) {
    const packets = [];
    for (let k = 0; k < 76; k++, index++) {
      const ns = T0 + BigInt(index) * 1327104n;
      packets.push({ stamp: time(ns), data: vlp16Packet(index, Number((ns / 1000n) % 3600000000n)), stamp_ns: ns });
    }
    const scanNs = packets[packets.length - 1].stamp_ns;
    put(scanNs + 500000n, "/velodyne_packets", ser("/velodyne_packets", { header: header(scanNs, "velodyne"), packets: packets.map((p) => ({ stamp: p.stamp, data: p.data })) }));
    content.topics["/velodyne_packets"].push({ stamp_ns: scanNs, packets: packets.map((p) => ({ stamp_ns: p.stamp_ns, data: hex(p.data) })) });
  }

  // Ouster-like (t: uint32 ns after the header stamp) and Hesai-like (timestamp: float64 s, absolute).
  const layouts = {
    "/os_cloud_node/points": { fields: [["x", 0, 7], ["y", 4, 7], ["z", 8, 7], ["intensity", 12, 7], ["t", 16, 6], ["ring", 20, 4]], step: 24 },
    "/hesai/pandar": { fields: [["x", 0, 7], ["y", 4, 7], ["z", 8, 7], ["intensity", 12, 7], ["timestamp", 16, 8], ["ring", 24, 4]], step: 26 },
  };
  for (const [topic, layout] of Object.entries(layouts)) {
    await channel(topic, "sensor_msgs/msg/PointCloud2");
    content.topics[topic] = [];
    for (let i = 0; i < 2; i++) {
      const ns = T0 + BigInt(i) * 100000000n;
      const points = [];
      const data = Buffer.alloc(layout.step * 100);
      for (let k = 0; k < 100; k++) {
        const r = uniform(2, 20), az = uniform(-Math.PI, Math.PI);
        const p = { x: Math.fround(r * Math.cos(az)), y: Math.fround(r * Math.sin(az)), z: Math.fround(uniform(-1, 1)),
                    intensity: Math.floor(rand() * 100), ring: Math.floor(rand() * 16), t: Math.floor(rand() * 90000000) };
        const at = k * layout.step;
        data.writeFloatLE(p.x, at); data.writeFloatLE(p.y, at + 4); data.writeFloatLE(p.z, at + 8); data.writeFloatLE(p.intensity, at + 12);
        if (topic === "/hesai/pandar") {
          data.writeDoubleLE(Number(ns + BigInt(p.t)) / 1e9, at + 16); data.writeUInt16LE(p.ring, at + 24);
          p.timestamp = Number(ns + BigInt(p.t)) / 1e9 - Number(ns) / 1e9;  // relative, as the test compares
        } else {
          data.writeUInt32LE(p.t, at + 16); data.writeUInt16LE(p.ring, at + 20);
        }
        points.push(p);
      }
      const fields = layout.fields.map(([name, offset, datatype]) => ({ name, offset, datatype, count: 1 }));
      put(ns + 100000000n, topic, ser(topic, { header: header(ns, "lidar"), height: 1, width: 100, fields, is_bigendian: false,
                                             point_step: layout.step, row_step: layout.step * 100, data, is_dense: true }));
      content.topics[topic].push({ stamp_ns: ns, points });
    }
  }

  writes.sort((a, b) => (a[0] < b[0] ? -1 : a[0] > b[0] ? 1 : 0));
  let sequence = 0;
  for (const [t, topic, bytes] of writes) {
    await writer.addMessage({ channelId: channels[topic].id, sequence: sequence++, logTime: t, publishTime: t, data: bytes });
  }
  await writer.end();
  fs.writeFileSync(out, Buffer.concat(chunks));
  // --messages-out FILE: the same serialized messages as JSON lines, for the rosbag2 sqlite3
  // writer (write_rosbag2_db3.py).
  const messagesOut = flags.find((f) => f.startsWith("--messages-out="));
  if (messagesOut) {
    const lines = writes.map(([t, topic, bytes]) => JSON.stringify({ topic, type: channels[topic].type,
      encoding: topic === "/imu/json" ? "json" : "cdr", t: t.toString(), data: hex(bytes) }));
    fs.writeFileSync(messagesOut.slice("--messages-out=".length), lines.join("\n") + "\n");
  }
  content.receive_ns = {};
  for (const [t, topic] of writes) (content.receive_ns[topic] ||= []).push(t);
  // Stamps as exact decimal strings: JSON numbers above 2^53 would lose digits.
  fs.writeFileSync(description, JSON.stringify(content, (k, v) => (typeof v === "bigint" ? v.toString() : v)));
}

main().catch((e) => { console.error(e); process.exit(1); });
