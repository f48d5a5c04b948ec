// A test autopilot for licd's MAVLink companion link, written with node-mavlink (an
// implementation independent of licd's): it plays PX4's side over UDP or a serial pty pair
// (socat) and checks what licd does.
//   node mavlink_autopilot.js --licd EXE --config FILE --replay DIR --status SOCKET
//        --transport udp|serial --seconds S [--offset-ms X] [--chatty HZ] [--workdir DIR]
//        [--licd-udp PORT] [--signing-key HEX]
// --licd-udp: licd's link is configured in its file (discovery on PORT): the autopilot speaks
// first, to that port. --signing-key: every frame the autopilot sends is signed with the key
// (node-mavlink's signature code), and every frame from licd must carry a valid signature.
// The autopilot (system 1, component 1: MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_PX4) sends HEARTBEAT
// at 1 Hz and TIMESYNC requests at 10 Hz; its clock is CLOCK_MONOTONIC + offset (licd's clock
// plus a known offset). It answers licd's TIMESYNC requests, decodes ODOMETRY, and after
// `seconds` reads `licd status`. Checks: licd's HEARTBEAT fields; every TIMESYNC answer echoes
// ts1, carries tc1 in licd's CLOCK_MONOTONIC and comes within 10 ms (median; max reported);
// licd's offset estimate within 1 ms of the offset applied; ODOMETRY decoded with the fields
// PX4 reads. Prints one JSON line of figures; exits 0 (pass), 1 (fail) or 77 (skip).
'use strict';
const { spawn, execFile } = require('child_process');
const dgram = require('dgram');
const fs = require('fs');
const path = require('path');
const { PassThrough } = require('stream');

let mavlink;
try {
  mavlink = require('node-mavlink');
} catch (e) {
  console.log('SKIP: npm package node-mavlink not installed (scripts/install-deps.sh runs npm ci in tests/daemon/js)');
  process.exit(77);
}

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
const seconds = Number(args.seconds || 12);
const offsetNs = BigInt(Math.round(Number(args['offset-ms'] || 123456.789) * 1e6));
const chattyHz = Number(args.chatty || 0);
const workdir = args.workdir || fs.mkdtempSync('/tmp/licd_ap_');

const failures = [];
const fail = (m) => failures.push(m);
const nowNs = () => process.hrtime.bigint();  // CLOCK_MONOTONIC (libuv's uv_hrtime)
const autopilotNs = () => nowNs() + offsetNs;

const signingKey = args['signing-key'] ? Buffer.from(args['signing-key'], 'hex') : null;
const protocol = signingKey ? new mavlink.MavLinkProtocolV2(1, 1, mavlink.MavLinkProtocolV2.IFLAG_SIGNED)
  : new mavlink.MavLinkProtocolV2(1, 1);
let seq = 0, signingUnits = 0, signedFromLicd = 0;
let writeFrame = null;  // set by the transport
// Signed as node-mavlink's sendSigned does, with a timestamp (10 us units since 2015) that
// strictly increases also within one millisecond.
function signed(frame) {
  const out = Buffer.concat([frame, Buffer.alloc(mavlink.MavLinkPacketSignature.SIGNATURE_LENGTH)]);
  const signature = new mavlink.MavLinkPacketSignature(out);
  signingUnits = Math.max(signingUnits + 1, (Date.now() - mavlink.MavLinkProtocolV2.SIGNATURE_START_TIME) * 100);
  signature.linkId = 0;
  signature.timestamp = signingUnits;
  signature.signature = signature.calculate(signingKey);
  return out;
}
function send(msg) {
  if (!writeFrame) return;
  const frame = protocol.serialize(msg, seq++ & 0xff);
  writeFrame(signingKey ? signed(frame) : frame);
}

// --- what arrives from licd -------------------------------------------------------------------
const input = new PassThrough();
const splitter = new mavlink.MavLinkPacketSplitter({}, { magicNumbers: mavlink.MSG_ID_MAGIC_NUMBER });
const parser = input.pipe(splitter).pipe(new mavlink.MavLinkPacketParser());
const heartbeats = [];
const answerDelaysMs = [];
const pending = new Map();  // our TIMESYNC ts1 -> the licd-clock instant it was sent
let odometry = 0, odometryBytes = 0, bytesIn = 0, licdRequests = 0;
let firstHeartbeatNs = null, lastOdometry = null;
let firstOdometryNs = null, lastOdometryNs = null, bytesAtFirstOdometry = 0, bytesAtLastOdometry = 0;

parser.on('data', (p) => {
  const id = p.header.msgid;
  if (signingKey) {
    if (!p.signature || !p.signature.matches(signingKey)) return fail(`frame ${id} from licd not signed with the key`);
    signedFromLicd++;
  }
  if (id === mavlink.minimal.Heartbeat.MSG_ID) {
    const h = p.protocol.data(p.payload, mavlink.minimal.Heartbeat);
    heartbeats.push({ sysid: p.header.sysid, compid: p.header.compid, type: h.type, autopilot: h.autopilot,
      status: h.systemStatus, version: h.mavlinkVersion });
    if (firstHeartbeatNs === null) firstHeartbeatNs = nowNs();
  } else if (id === mavlink.common.TimeSync.MSG_ID) {
    const t = p.protocol.data(p.payload, mavlink.common.TimeSync);
    const rx = nowNs();
    if (BigInt(t.tc1) === 0n) {  // licd's own request: answer in the autopilot's clock
      licdRequests++;
      const a = new mavlink.common.TimeSync();
      a.tc1 = autopilotNs();
      a.ts1 = BigInt(t.ts1);
      a.targetSystem = p.header.sysid;
      a.targetComponent = p.header.compid;
      send(a);
      return;
    }
    const ts1 = BigInt(t.ts1);
    if (!pending.has(ts1)) return fail(`TIMESYNC answer with a ts1 never sent: ${ts1}`);
    const sentLicdNs = pending.get(ts1);
    pending.delete(ts1);
    const tc1 = BigInt(t.tc1);
    // tc1 is licd's clock (= ours without the offset), read between our send and this receipt.
    if (tc1 < sentLicdNs || tc1 > rx) fail(`TIMESYNC tc1 ${tc1} outside [${sentLicdNs}, ${rx}]: not licd's CLOCK_MONOTONIC`);
    if (t.targetSystem !== 1 || t.targetComponent !== 1) fail(`TIMESYNC answer targets ${t.targetSystem}/${t.targetComponent}`);
    // Requests written before licd's link was up wait in a pty buffer: not an answer delay.
    if (firstHeartbeatNs !== null && sentLicdNs > firstHeartbeatNs) answerDelaysMs.push(Number(rx - sentLicdNs) / 1e6);
  } else if (id === mavlink.common.Odometry.MSG_ID) {
    const o = p.protocol.data(p.payload, mavlink.common.Odometry);
    odometry++;
    odometryBytes += p.buffer.length;
    lastOdometryNs = nowNs();
    bytesAtLastOdometry = bytesIn;
    if (firstOdometryNs === null) {
      firstOdometryNs = lastOdometryNs;
      bytesAtFirstOdometry = bytesIn;
    }
    lastOdometry = o;
    if (o.frameId !== mavlink.common.MavFrame.LOCAL_FRD) fail('ODOMETRY frame_id not LOCAL_FRD');
    if (o.childFrameId !== mavlink.common.MavFrame.BODY_FRD) fail('ODOMETRY child_frame_id not BODY_FRD');
    if (o.estimatorType !== mavlink.common.MavEstimatorType.VIO) fail('ODOMETRY estimator_type not VIO');
    if (Math.abs(Math.hypot(...o.q) - 1) > 1e-5) fail(`ODOMETRY |q| = ${Math.hypot(...o.q)}`);
    if (![o.x, o.y, o.z, o.vx, o.vy, o.vz].every(Number.isFinite)) fail('ODOMETRY position/velocity not finite');
  }
});

// --- the autopilot's own traffic -------------------------------------------------------------
function heartbeat() {
  const h = new mavlink.minimal.Heartbeat();
  h.type = mavlink.minimal.MavType.QUADROTOR;
  h.autopilot = mavlink.minimal.MavAutopilot.PX4;
  h.baseMode = 0;
  h.customMode = 0;
  h.systemStatus = mavlink.minimal.MavState.STANDBY;
  h.mavlinkVersion = 3;
  send(h);
}
function timesyncRequest() {
  const t = new mavlink.common.TimeSync();
  t.tc1 = 0n;
  t.ts1 = autopilotNs();
  t.targetSystem = 0;
  t.targetComponent = 0;
  pending.set(t.ts1, nowNs());
  send(t);
}
function chatter() {  // what a busy autopilot streams: attitude, status text, an unknown id
  const a = new mavlink.common.Attitude();
  a.timeBootMs = Number((nowNs() / 1000000n) & 0xffffffffn);
  send(a);
  if (seq % 50 === 0) {
    const s = new mavlink.common.StatusText();
    s.severity = mavlink.common.MavSeverity.INFO;
    s.text = 'test autopilot: chatter';
    send(s);
  }
}

// --- transports ------------------------------------------------------------------------------
function startUdp(onReady) {
  const sock = dgram.createSocket('udp4');
  let licdAddress = args['licd-udp'] ? { address: '127.0.0.1', port: Number(args['licd-udp']) } : null;
  sock.on('message', (msg, rinfo) => {
    licdAddress = rinfo;  // answer where licd's datagrams come from (its link socket)
    bytesIn += msg.length;
    input.write(msg);
  });
  sock.bind(0, '127.0.0.1', () => {
    writeFrame = (buf) => { if (licdAddress) sock.send(buf, licdAddress.port, licdAddress.address); };
    onReady(args['licd-udp'] ? [] : ['--mavlink-out', `127.0.0.1:${sock.address().port}`], () => sock.close());
  });
}

function startSerial(onReady) {
  const ap = path.join(workdir, 'autopilot.tty'), licdEnd = path.join(workdir, 'licd.tty');
  const socat = spawn('socat', [`pty,raw,echo=0,link=${ap}`, `pty,raw,echo=0,link=${licdEnd}`], { stdio: 'ignore' });
  const waitLinks = () => {
    if (!fs.existsSync(ap) || !fs.existsSync(licdEnd)) return setTimeout(waitLinks, 20);
    const fd = fs.openSync(ap, 'r+');
    const rx = fs.createReadStream(null, { fd, autoClose: false, highWaterMark: 4096 });
    rx.on('data', (b) => { bytesIn += b.length; input.write(b); });
    rx.on('error', () => {});
    writeFrame = (buf) => fs.write(fd, buf, () => {});
    onReady(['--mavlink-serial', `${licdEnd}:921600`], () => { rx.destroy(); fs.closeSync(fd); socat.kill(); });
  };
  waitLinks();
}

// --- the run ---------------------------------------------------------------------------------
// `licd status`, asynchronously (the event loop keeps answering TIMESYNC meanwhile).
function licdStatus(done) {
  execFile(args.licd, ['status', '--socket', args.status], { timeout: 10000 }, (error, stdout) => {
    try {
      done(error ? null : JSON.parse(stdout.toString()));
    } catch (e) {
      done(null);
    }
  });
}

const start = args.transport === 'serial' ? startSerial : startUdp;
start((linkArgs, closeLink) => {
  const licd = spawn(args.licd, ['--config', args.config, '--replay', args.replay, '--status-socket', args.status, ...linkArgs],
    { stdio: ['ignore', 'ignore', fs.openSync(path.join(workdir, 'licd_err.txt'), 'w')] });
  let licdExited = false;
  licd.on('exit', () => { licdExited = true; });
  const timers = [setInterval(heartbeat, 1000), setInterval(timesyncRequest, 100)];
  if (chattyHz > 0) timers.push(setInterval(() => { for (let i = 0; i < chattyHz / 100; i++) chatter(); }, 10));
  heartbeat();
  const t0 = nowNs();
  // (The recording outlasts that: test_licd_mavlink writes seconds + 25 s.)
  // The offset 10 s after licd's first HEARTBEAT; a query that fails (a loaded machine) is
  // asked again, and the run is not ended before it has an answer (up to 20 s more).
  let statusAt10s = null, asking = false;
  const poll = setInterval(() => {
    if (firstHeartbeatNs !== null && statusAt10s === null && !asking && nowNs() - firstHeartbeatNs >= 10_000_000_000n) {
      asking = true;
      licdStatus((s) => {
        asking = false;
        if (s) statusAt10s = s;
      });
    }
  }, 100);
  const deadline = Date.now() + seconds * 1000 + 20000;
  const stopWhenMeasured = () => {
    if (statusAt10s === null && Date.now() < deadline) return setTimeout(stopWhenMeasured, 100);
    licdStatus((status) => {
      timers.forEach(clearInterval);
      clearInterval(poll);
      const done = () => { closeLink(); input.end(); finish(status || {}, statusAt10s, Number(nowNs() - t0) / 1e9); };
      if (licdExited) return done();  // the replay ended first
      licd.on('exit', done);
      licd.kill('SIGTERM');
    });
  };
  setTimeout(stopWhenMeasured, seconds * 1000);
});

function finish(status, statusAt10s, elapsedS) {
  const link = status['outputs.mavlink[0]'] || {};
  const ts10 = (statusAt10s || {})['outputs.mavlink[0].timesync'] || {};
  const applied = Number(offsetNs) / 1e6;
  if (heartbeats.length < Math.floor(seconds) - 3) fail(`${heartbeats.length} HEARTBEATs from licd in ${seconds} s`);
  for (const h of heartbeats) {
    if (h.sysid !== 1) fail(`HEARTBEAT system id ${h.sysid}: licd should follow the autopilot's (1)`);
    if (h.compid !== 197) fail(`HEARTBEAT component ${h.compid}, not MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY`);
    if (h.type !== mavlink.minimal.MavType.ONBOARD_CONTROLLER) fail(`HEARTBEAT type ${h.type}`);
    if (h.autopilot !== mavlink.minimal.MavAutopilot.INVALID) fail(`HEARTBEAT autopilot ${h.autopilot}`);
    if (![3, 4, 5].includes(h.status)) fail(`HEARTBEAT system_status ${h.status}`);
    if (h.version !== 3) fail(`HEARTBEAT mavlink_version ${h.version}`);
  }
  const sorted = [...answerDelaysMs].sort((a, b) => a - b);
  const q = (f) => (sorted.length ? sorted[Math.min(sorted.length - 1, Math.floor(f * sorted.length))] : NaN);
  if (sorted.length < 20) fail(`only ${sorted.length} TIMESYNC answers`);
  if (!(q(0.5) < 10)) fail(`TIMESYNC answered in a median ${q(0.5)} ms (goal: 10 ms)`);
  if (licdRequests < 5) fail(`licd sent ${licdRequests} TIMESYNC requests`);
  const offsetAt10s = ts10.offset_ms;
  if (typeof offsetAt10s !== 'number') fail(`no offset in licd status 10 s after the link started: ${JSON.stringify(ts10)}`);
  else if (Math.abs(offsetAt10s - applied) > 1) fail(`offset after 10 s ${offsetAt10s} ms, applied ${applied} ms`);
  if (odometry < 10) fail(`${odometry} ODOMETRY frames decoded`);
  if (signingKey && signedFromLicd < 10) fail(`only ${signedFromLicd} signed frames from licd`);
  if (signingKey && link.signing !== 'on') fail(`licd status says signing ${link.signing}`);
  if (splitter.invalidPackages !== 0) fail(`${splitter.invalidPackages} invalid packets from licd`);
  // licd's own IMU sample -> pose sent histogram, printed when it stops.
  const err = fs.readFileSync(path.join(workdir, 'licd_err.txt')).toString();
  const lat = /latency IMU sample -> pose sent: (\d+) samples, p50 (\d+) us, p99 (\d+) us, max (\d+) us/.exec(err);
  // The link while ODOMETRY streams: everything licd sent between the first and last ODOMETRY.
  const streamS = firstOdometryNs !== null ? Number(lastOdometryNs - firstOdometryNs) / 1e9 : 0;
  const streamBytesPerS = streamS > 0 ? (bytesAtLastOdometry - bytesAtFirstOdometry) / streamS : 0;
  const summary = {
    transport: args.transport, elapsed_s: elapsedS, heartbeats: heartbeats.length, last_status: heartbeats.length ? heartbeats[heartbeats.length - 1].status : null,
    timesync_answers: sorted.length, answer_ms_p50: q(0.5), answer_ms_p99: q(0.99), answer_ms_max: sorted[sorted.length - 1],
    licd_requests: licdRequests, offset_applied_ms: applied, offset_at_10s_ms: offsetAt10s,
    offset_error_at_10s_ms: offsetAt10s - applied, uncertainty_at_10s_ms: ts10.uncertainty_ms, rtt_at_10s_ms: ts10.rtt_ms,
    odometry, odometry_frame_bytes: odometry ? odometryBytes / odometry : 0, bytes_from_licd: bytesIn,
    odometry_hz: streamS > 0 ? (odometry - 1) / streamS : 0, streaming_s: streamS,
    bytes_per_s_from_licd: streamBytesPerS, link_use_at_921600: streamBytesPerS * 10 / 921600,
    signed_from_licd: signedFromLicd, licd_link: link, last_odometry_quality: lastOdometry ? lastOdometry.quality : null, chatty_hz: chattyHz,
    licd_latency_samples: lat ? Number(lat[1]) : null, licd_latency_p50_us: lat ? Number(lat[2]) : null,
    licd_latency_p99_us: lat ? Number(lat[3]) : null, licd_latency_max_us: lat ? Number(lat[4]) : null,
  };
  console.log(JSON.stringify(summary));
  failures.forEach((f) => console.error('FAIL:', f));
  if (failures.length) console.error(err.slice(-3000));
  process.exit(failures.length ? 1 : 0);
}
