// The independent decoder for cross-checks: the npm package @foxglove/velodyne-cloud decodes
// the first N data packets (UDP 2368) of a classic pcap; prints one CSV row per point:
// packet,x,y,z,intensity,laser,azimuth. (foxglove uses the block azimuth for every laser.)
//   node tests/peer/foxglove_decode.mjs NODE_MODULES_DIR CAPTURE.pcap N
import { readFileSync } from "node:fs";
import { createRequire } from "node:module";

const [modules, capture, countArg] = process.argv.slice(2);
const vc = createRequire(modules + "/")("@foxglove/velodyne-cloud");
const file = readFileSync(capture);
if (file.readUInt32LE(0) !== 0xa1b2c3d4) throw new Error("expected a little-endian microsecond pcap");
const limit = Number(countArg ?? 100);
const transformer = new vc.Transformer(new vc.Calibration(vc.Model.HDL32E), { minRange: 0, maxRange: 131 });
const rows = ["packet,x,y,z,intensity,laser,azimuth"];
let packet = 0;
for (let off = 24; off + 16 <= file.length && packet < limit; ) {
  const caplen = file.readUInt32LE(off + 8);
  const frame = file.subarray(off + 16, off + 16 + caplen);
  off += 16 + caplen;
  if (frame.length !== 42 + 1206 || frame.readUInt16BE(36) !== 2368) continue;
  const cloud = new vc.PointCloud({ stamp: 0, maxPoints: vc.RawPacket.MAX_POINTS_PER_PACKET * 2 });
  transformer.unpack(new vc.RawPacket(new Uint8Array(frame.subarray(42))), 0, 0, cloud);
  for (let i = 0; i < cloud.width; i++) {
    const p = cloud.point(i);
    rows.push([packet, p.x, p.y, p.z, p.intensity, p.ring, p.azimuth].join(","));
  }
  packet++;
}
console.log(rows.join("\n"));
