// The far end of a MAVLink test, written with node-mavlink (an independent implementation):
//   node peer.cjs PORT IMU.csv ALTITUDE_M OUT.json
// Sends GLOBAL_POSITION_INT with the altitude, then the IMU log as HIGHRES_IMU (time_usec =
// t_s), to 127.0.0.1:PORT, from the autopilot's IDs (1, 1); then decodes whatever comes back
// and writes it to OUT.json once the link has been quiet for 2 s (or after 60 s in all).
'use strict';
const dgram = require('dgram');
const fs = require('fs');
const { MavLinkProtocolV2, MavLinkPacketSplitter, MavLinkPacketParser, minimal, common } = require('node-mavlink');

const [port, imuCsv, altitudeM, outPath] = process.argv.slice(2);
const rows = fs.readFileSync(imuCsv, 'utf8').trim().split('\n');
const head = rows.shift().split(',');
const col = (name) => head.indexOf(name);
const imu = rows.map((r) => r.split(',').map(Number));

const sock = dgram.createSocket('udp4');
const protocol = new MavLinkProtocolV2(1, 1);
let seq = 0;
const send = (msg) => new Promise((ok) => sock.send(protocol.serialize(msg, seq++ & 255), Number(port), '127.0.0.1', ok));

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const got = { attitude: [], attitude_quaternion: [], heartbeats: 0, sysid: null, compid: null, bad: 0 };
let last = Date.now();
const splitter = new MavLinkPacketSplitter();
splitter.pipe(new MavLinkPacketParser()).on('data', (packet) => {
  last = Date.now();
  const cls = REGISTRY[packet.header.msgid];
  if (!cls) return;
  const d = packet.protocol.data(packet.payload, cls);
  got.sysid = packet.header.sysid;
  got.compid = packet.header.compid;
  if (packet.header.msgid === 0) got.heartbeats++;
  if (packet.header.msgid === 30) got.attitude.push({ time_boot_ms: d.timeBootMs, roll: d.roll, pitch: d.pitch, yaw: d.yaw });
  if (packet.header.msgid === 31) got.attitude_quaternion.push({ q: [d.q1, d.q2, d.q3, d.q4] });
});
sock.on('message', (buf) => splitter.write(buf));

async function main() {
  const g = new common.GlobalPositionInt();
  g.timeBootMs = 0;
  g.relativeAlt = Math.round(Number(altitudeM) * 1000);
  await send(g);
  for (const r of imu) {
    const m = new common.HighresImu();
    m.timeUsec = BigInt(Math.round(r[col('t_s')] * 1e6));
    m.xgyro = r[col('gx_rad_s')];
    m.ygyro = r[col('gy_rad_s')];
    m.zgyro = r[col('gz_rad_s')];
    m.fieldsUpdated = 0x38;  // the three gyro axes
    await send(m);
    await new Promise((ok) => setTimeout(ok, 1));  // paced, as an IMU stream is
  }
  last = Date.now();
}

const start = Date.now();
const timer = setInterval(() => {
  const quiet = Date.now() - last > 2000 && got.attitude.length > 0;
  if (quiet || Date.now() - start > 60000) {
    fs.writeFileSync(outPath, JSON.stringify(got));
    clearInterval(timer);
    sock.close();
  }
}, 100);
sock.bind(0, '127.0.0.1', () => main());
