// Peer measurement for docs/BENCHMARKS.md: the npm decoder @foxglove/velodyne-cloud on the
// same capture as bench_hdl32e_decode, one core, packets held in memory. foxglove does not
// assemble revolutions, so, as its users do, packets are grouped into one PointCloud per
// revolution (181 packets at 600 rpm) before unpacking.
//   node tests/bench/foxglove_peer.mjs NODE_MODULES_DIR CAPTURE.pcap [SECONDS]
import { readFileSync } from "node:fs";
import { createRequire } from "node:module";

const [modules, capture, secondsArg] = process.argv.slice(2);
const require = createRequire(modules + "/");
const vc = require("@foxglove/velodyne-cloud");

// Classic little-endian pcap, Ethernet/IPv4/UDP: keep 1206-byte payloads to port 2368.
const file = readFileSync(capture);
if (file.readUInt32LE(0) !== 0xa1b2c3d4) throw new Error("expected a little-endian microsecond pcap");
const packets = [];
for (let off = 24; off + 16 <= file.length; ) {
  const caplen = file.readUInt32LE(off + 8);
  const frame = file.subarray(off + 16, off + 16 + caplen);
  off += 16 + caplen;
  if (frame.length === 42 + 1206 && frame.readUInt16BE(36) === 2368) packets.push(new Uint8Array(frame.subarray(42)));
}

const transformer = new vc.Transformer(new vc.Calibration(vc.Model.HDL32E), { minRange: 0, maxRange: 131 });
const perCloud = 181;
// "fresh": a new PointCloud per revolution, as the library's examples do.
function passFresh() {
  let points = 0;
  for (let i = 0; i < packets.length; i += perCloud) {
    const n = Math.min(perCloud, packets.length - i);
    const cloud = new vc.PointCloud({ stamp: 0, maxPoints: n * vc.RawPacket.MAX_POINTS_PER_PACKET });
    for (let k = 0; k < n; k++) transformer.unpack(new vc.RawPacket(packets[i + k]), 0, 0, cloud);
    cloud.trim();
    points += cloud.width;
  }
  return points;
}
// "reused": one PointCloud allocated once and rewound (width = 0) per revolution: the
// library's best case, with no allocation per scan (what tnr does).
const reused = new vc.PointCloud({ stamp: 0, maxPoints: perCloud * vc.RawPacket.MAX_POINTS_PER_PACKET });
function passReused() {
  let points = 0;
  for (let i = 0; i < packets.length; i += perCloud) {
    const n = Math.min(perCloud, packets.length - i);
    reused.width = 0;
    for (let k = 0; k < n; k++) transformer.unpack(new vc.RawPacket(packets[i + k]), 0, 0, reused);
    points += reused.width;
  }
  return points;
}

function measure(pass, seconds) {
  for (let i = 0; i < 5; i++) pass();  // warm-up: let the JIT compile the hot path
  let points = 0, passes = 0, elapsed = 0;
  const start = process.hrtime.bigint();
  while (elapsed < seconds) {
    points += pass();
    passes++;
    elapsed = Number(process.hrtime.bigint() - start) / 1e9;
  }
  return { points_per_pass: points / passes, passes, seconds: elapsed, points_per_second: points / elapsed,
           packets_per_second: (packets.length * passes) / elapsed };
}

const seconds = Number(secondsArg ?? 5);
console.log(JSON.stringify({
  decoder: "@foxglove/velodyne-cloud", node: process.version, packets: packets.length,
  fresh: measure(passFresh, seconds), reused: measure(passReused, seconds),
}));
