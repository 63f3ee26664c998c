#!/usr/bin/env bash
# The soak benchmark (issue #20; not in CI): the loop world driven round for an hour by
# `tnr repeat --drive --laps N` against `tnr sim --serve` (scripts/closed_loop_endurance.sh),
# sampling every 10 s the drive's resident memory (/proc/PID/status VmRSS) and its counters
# (`tnr status --json` over its status socket). At the end it checks what a soak is for:
#   - memory flat: VmRSS after the first lap grows by less than 1 MiB to the end;
#   - no counter drifting: no scan left unlocalised after the first lap, no stop, the scan rate
#     10 Hz +-2 % in every interval;
#   - every scan accounted for: TRAJ.csv has one row per scan the drive reports, and
#     localised + rejected + lost = scans.
#   scripts/soak.sh [SECONDS] [OUT_DIR]      (default 3600 s, /tmp/tnr-soak)
# Prints the samples' summary and exits 1 when a check fails. RT and SIM_RT as in
# closed_loop_endurance.sh (RT="chrt -f 10" SIM_RT="chrt -f 20" as the service would run).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-3600}
out=${2:-/tmp/tnr-soak}
tnr=${TNR:-build/tools/tnr}
laps=$(((seconds + 109) / 110))  # ~110 s a lap of the loop world at the tracker's speed
mkdir -p "$out"
export TNR_STATUS_SOCKET=$out/tnr.sock
TNR=$tnr scripts/closed_loop_endurance.sh "$out" "$laps" >"$out/endurance.txt" 2>&1 &
endurance=$!
samples=$out/samples.csv
echo "t_s,rss_kb,scans,localised,stops" >"$samples"
start=$(date +%s.%N)
while kill -0 $endurance 2>/dev/null; do
  sleep 10
  pid=$(pgrep -f "tnr repeat --map $out/pruned.tnrmap" | head -1 || true)
  [[ -n $pid ]] || continue
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  status=$($tnr status --socket "$TNR_STATUS_SOCKET" --json 2>/dev/null || true)
  [[ -n $rss && -n $status ]] || continue
  python3 - "$status" "$(date +%s.%N)" "$start" "$rss" >>"$samples" <<'EOF'
import json, sys
s = json.loads(sys.argv[1])
scans, localised = s.get("scans", 0), s.get("localised_scans", 0)
print(f"{float(sys.argv[2]) - float(sys.argv[3]):.3f},{sys.argv[4]},{scans},{localised},{s.get('stops', 0)}")
EOF
done
rc=0
wait $endurance || rc=$?
cat "$out/endurance.txt"
python3 - "$samples" "$out/drive/drive.json" "$out/drive/traj.csv" <<'EOF' || rc=1
import json, sys
rows = [list(map(float, l.split(","))) for l in open(sys.argv[1]).read().split("\n")[1:] if l]
drive = json.load(open(sys.argv[2]))
traj_rows = sum(1 for _ in open(sys.argv[3])) - 1
ok = True
def check(name, good, text):
    global ok
    ok &= good
    print(f"{'ok  ' if good else 'FAIL'} {name}: {text}")
if len(rows) < 3:
    check("samples", False, f"{len(rows)} samples")
    sys.exit(1)
warm = [r for r in rows if r[0] >= 120] or rows  # after the first lap: start-up allocations done
rss0, rss1, rssmax = warm[0][1], warm[-1][1], max(r[1] for r in warm)
check("memory flat", rss1 - rss0 < 1024 and rssmax - rss0 < 1024,
      f"VmRSS {rss0:.0f} kB at {warm[0][0]:.0f} s, {rss1:.0f} kB at {warm[-1][0]:.0f} s, max {rssmax:.0f} kB")
rate = [(b[2] - a[2]) / (b[0] - a[0]) for a, b in zip(warm, warm[1:]) if b[0] > a[0]]
check("scan rate", all(abs(x - 10) < 0.2 for x in rate[1:-1]) if len(rate) > 2 else True,
      f"{min(rate):.2f}-{max(rate):.2f} scans/s over {len(rate)} intervals")
missed0, missed1 = warm[0][2] - warm[0][3], warm[-1][2] - warm[-1][3]
check("no counter drifting", missed1 == missed0 and warm[-1][4] == 0,
      f"scans not localised {missed0:.0f} after the first lap, {missed1:.0f} at the end; stops {warm[-1][4]:.0f}")
scans = drive.get("scans", -1)
check("every scan accounted for", traj_rows == scans and
      drive.get("localised", 0) + drive.get("rejected", 0) + drive.get("lost", 0) == scans,
      f"{scans} scans, {traj_rows} TRAJ rows, localised {drive.get('localised')} + rejected {drive.get('rejected')} + lost {drive.get('lost')}")
check("completed", drive.get("completed") is True, f"{drive.get('laps_completed')} of {drive.get('laps')} laps, "
      f"{drive.get('distance_m', 0):.1f} m in {drive.get('seconds', 0):.0f} s, allocations after start {drive.get('allocations_after_start')}")
sys.exit(0 if ok else 1)
EOF
exit $rc
