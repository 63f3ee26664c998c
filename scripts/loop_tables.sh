#!/usr/bin/env bash
# Seed 002's Tables 1-3 for tnr's worlds (docs/loop_closing.md): each loop taught once, closed,
# and its end pose after returning to the start as the wheel odometry, the teach ICP chain and
# the closed map give it, each against the simulator's truth; and every node's error.
#   scripts/loop_tables.sh [OUT_DIR] [WORLD:ROUTE ...]    (default /tmp/tnr-loops campus:inner campus:outer)
# ICP=FILE runs teach and loop closing with another icp.yaml (e.g. class_aware: true for the
# classes' effect, seed 002 Section 6.2); the file sits beside copies of the shipped
# teach_repeat.yaml and elevation.yaml. Prints one markdown table per loop. Steps whose output
# is in OUT_DIR are not run again (remove the folder to start over).
set -euo pipefail
cd "$(dirname "$0")/.."
export TNR_CONFIG_DIR="${TNR_CONFIG_DIR:-$PWD/config}"
out=${1:-/tmp/tnr-loops}
shift || true
loops=("$@")
[[ ${#loops[@]} -gt 0 ]] || loops=(campus:inner campus:outer)
tnr=${TNR:-build/tools/tnr}
mkdir -p "$out"
teach_config=()
loop_config=()
if [[ -n ${ICP:-} ]]; then
  mkdir -p "$out/config"
  cp config/teach_repeat.yaml config/elevation.yaml "$out/config/"
  cp "$ICP" "$out/config/icp.yaml"
  teach_config=(--config "$out/config/teach_repeat.yaml")
  loop_config=(--config "$out/config/icp.yaml")
fi
for loop in "${loops[@]}"; do
  world=${loop%%:*} route=${loop#*:}
  d=$out/$world-$route
  mkdir -p "$d"
  [[ -f $d/teach/meta.json ]] || $tnr sim --world "$world" --route "$route" --pass teach --out "$d/teach" >/dev/null
  [[ -f $d/dense.tnrmap ]] ||
    $tnr teach --lidar "$d/teach/lidar.pcap" --base "$d/teach/base.candump" --out "$d/dense.tnrmap" "${teach_config[@]}" --json >"$d/teach.json"
  [[ -f $d/closed.tnrmap ]] ||
    $tnr loopclose "$d/dense.tnrmap" -o "$d/closed.tnrmap" "${loop_config[@]}" --report "$d/loopclose_report.json" \
      --plot "$d/loopclose.png" --json >"$d/loopclose.json"
  $tnr inspect "$d/dense.tnrmap" --nodes "$d/dense_nodes.csv" >/dev/null
  $tnr inspect "$d/closed.tnrmap" --nodes "$d/closed_nodes.csv" >/dev/null
  $tnr odom "$d/teach/base.candump" --json >"$d/odom.json"
  python3 - "$d" "$world" "$route" <<'EOF'
import bisect, csv, json, math, sys
d, world, route = sys.argv[1:4]

# Rigid transforms as (R, t): R a 3x3 list of rows, t a 3-list (no numpy on a bare Debian).
def rot(r, p, y):  # R = Rz Ry Rx, as groundtruth.csv and NODES.csv have it
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]

def pose(x, y, z, r, p, w):
    return rot(r, p, w), [x, y, z]

def mul(A, B):
    (Ra, ta), (Rb, tb) = A, B
    R = [[sum(Ra[i][k] * Rb[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    return R, [sum(Ra[i][k] * tb[k] for k in range(3)) + ta[i] for i in range(3)]

def inv(A):
    R, t = A
    Rt = [[R[j][i] for j in range(3)] for i in range(3)]
    return Rt, [-sum(Rt[i][k] * t[k] for k in range(3)) for i in range(3)]

def rpy(R):
    return math.atan2(R[2][1], R[2][2]), -math.asin(max(-1, min(1, R[2][0]))), math.atan2(R[1][0], R[0][0])

def norm(v):
    return math.sqrt(sum(x * x for x in v))

def rows(path):
    with open(path) as f:
        return [[float(v) for v in r.values()] for r in csv.DictReader(f)]

truth = rows(f"{d}/teach/groundtruth.csv")  # t, x, y, z, roll, pitch, yaw of the base
times = [r[0] for r in truth]
ext = json.load(open(f"{d}/teach/meta.json"))["lidar_extrinsic"]
T_base_sensor = pose(*ext)

def truth_at(t):  # the nearest truth row (100 Hz)
    i = min(max(bisect.bisect_left(times, t), 0), len(times) - 1)
    if i > 0 and abs(times[i - 1] - t) < abs(times[i] - t): i -= 1
    return pose(*truth[i][1:7])

def error(T_true, T_est):
    R, t = mul(inv(T_true), T_est)
    return t, [math.degrees(a) for a in rpy(R)]

def node_errors(path):
    nodes = rows(path)  # id, t, x, y, z, roll, pitch, yaw of T_map_sensor
    S0, E0 = mul(truth_at(nodes[0][1]), T_base_sensor), pose(*nodes[0][2:8])
    pos, ang, xy, z = [], [], [], []
    for n in nodes:
        S, E = mul(inv(S0), mul(truth_at(n[1]), T_base_sensor)), mul(inv(E0), pose(*n[2:8]))
        t, _ = error(S, E)
        R, _ = mul(inv(S), E)
        pos.append(norm(t))
        ang.append(math.degrees(math.acos(max(-1, min(1, (R[0][0] + R[1][1] + R[2][2] - 1) / 2)))))
        # In the first node's frame: where the map puts the node against where it was.
        xy.append(math.hypot(E[1][0] - S[1][0], E[1][1] - S[1][1]))
        z.append(abs(E[1][2] - S[1][2]))
    end_t, end_a = error(S, E)
    return end_t, end_a, max(pos), sum(pos) / len(pos), max(ang), len(nodes), max(xy), sum(xy) / len(xy), max(z)

odom = json.load(open(f"{d}/odom.json"))["final"]
B = mul(inv(truth_at(times[0])), truth_at(times[-1]))
o_t, o_a = error(B, pose(odom["x"], odom["y"], B[1][2], *rpy(B[0])[:2], odom["yaw"]))  # planar: z, roll, pitch as true
chain = node_errors(f"{d}/dense_nodes.csv")
closed = node_errors(f"{d}/closed_nodes.csv")
lc = json.load(open(f"{d}/loopclose.json"))
teach = json.load(open(f"{d}/teach.json"))
length = teach["route_length_m"]
print(f"\n### {world} {route}: {length:.0f} m, {chain[5]} nodes; loop closing {lc['loops_found']} loops "
      f"({lc['loops_refused']} refused), {lc['iterations']} outer iterations, {lc['seconds']:.1f} s\n")
print("| end pose error | x (m) | y (m) | z (m) | roll (deg) | pitch (deg) | yaw (deg) | nodes: worst / mean (m) | worst horizontal / mean | worst height | worst angle |")
print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
print(f"| wheel odometry | {o_t[0]:.3f} | {o_t[1]:.3f} | (planar) | | | {o_a[2]:.2f} | | | | |")
for name, e in (("teach ICP chain", chain), ("after loop closing", closed)):
    t, a = e[0], e[1]
    print(f"| {name} | {t[0]:.3f} | {t[1]:.3f} | {t[2]:.3f} | {a[0]:.2f} | {a[1]:.2f} | {a[2]:.2f} | {e[2]:.3f} / {e[3]:.3f} | "
          f"{e[6]:.3f} / {e[7]:.3f} | {e[8]:.3f} | {e[4]:.2f} deg |")
print(f"\nchain drift: {100 * norm(chain[0]) / length:.2f} % of the route (end position error / length)")
json.dump({"world": world, "route": route, "length_m": length, "nodes": chain[5],
           "odometry_end": list(o_t) + list(o_a), "chain_end": list(chain[0]) + list(chain[1]),
           "closed_end": list(closed[0]) + list(closed[1]), "chain_worst_m": chain[2], "chain_mean_m": chain[3],
           "closed_worst_m": closed[2], "closed_mean_m": closed[3], "closed_worst_deg": closed[4],
           "chain_worst_xy_m": chain[6], "closed_worst_xy_m": closed[6], "chain_worst_z_m": chain[8], "closed_worst_z_m": closed[8],
           "loopclose": lc}, open(f"{d}/tables.json", "w"), indent=1)
EOF
done
