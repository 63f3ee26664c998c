#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and runs each for a bounded time.
#   scripts/fuzz.sh [SECONDS_PER_TARGET]   (default 60)
# The build is build-san/, the one `scripts/test.sh --sanitize` makes: after it, only the fuzz
# targets' own files are compiled here.
set -euo pipefail
cd "$(dirname "$0")/.."
TNR_WITH_FUZZ=1 source scripts/setup.sh
seconds=${1:-60}
source scripts/sanitize_flags.sh
cmake -S . -B build-san "${TNR_SANITIZE_FLAGS[@]}" "${TNR_CMAKE_CACHE[@]}" >/dev/null
targets=(fuzz_packet_decoder fuzz_pcap_reader fuzz_can_decoders fuzz_candump_parser fuzz_slcan_parser
  fuzz_cloud_readers fuzz_map_node_decoder fuzz_config_files fuzz_csv_readers)
cmake --build build-san -j"$(nproc)" --target "${targets[@]}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Seed corpora: the real captures and packets from tests/data.
mkdir -p "$work/pcap" "$work/packet" "$work/can" "$work/candump" "$work/slcan"
cp tests/data/*/*.pcap "$work/pcap/"
printf '\000' | cat - tests/data/foxglove-velodyne-cloud/HDL32E_PACKET1.derived.bin > "$work/packet/foxglove"
printf '(1700000000.123456) vcan0 02020482#F964F202\n(1700000000.200000) can0 003035E5#0000803F\n' > "$work/candump/seed"
printf 'C\rS8\rO\rT0000006580A0B0C0D0E0F1011\rt1232AABB\rr7FF0\r' > "$work/slcan/seed"
# The file readers' seeds are checked in (tests/fuzz/corpus/TARGET/: small valid files, the first
# byte picking the reader, and the inputs of the bugs found): copied into the work folder, so
# what a run adds never lands in the checkout.
for t in fuzz_cloud_readers fuzz_map_node_decoder fuzz_config_files fuzz_csv_readers; do
  mkdir -p "$work/$t"
  cp tests/fuzz/corpus/"$t"/* "$work/$t/"
done
export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1
# One target per core at a time (libFuzzer runs one process each): the same time per target,
# in less wall time. Each one's last lines are printed; any crash fails the script.
run() {  # target max_len corpus [extra flags]
  local target=$1 len=$2 corpus=$3
  shift 3
  build-san/tests/fuzz/"$target" -max_total_time="$seconds" -max_len="$len" -print_final_stats=1 "$@" "$work/$corpus" \
    >"$work/$target.log" 2>&1
}
jobs=()
launch() {
  while ((${#jobs[@]} >= $(nproc))); do
    wait "${jobs[0]}" || { tail -20 "$work/${names[0]}.log"; echo "fuzz: ${names[0]} failed"; exit 1; }
    tail -5 "$work/${names[0]}.log"
    jobs=("${jobs[@]:1}")
    names=("${names[@]:1}")
  done
  run "$@" &
  jobs+=($!)
  names+=("$1")
}
names=()
launch fuzz_packet_decoder 8192 packet
launch fuzz_pcap_reader 65536 pcap -rss_limit_mb=4096
launch fuzz_can_decoders 4096 can
launch fuzz_candump_parser 4096 candump
launch fuzz_slcan_parser 4096 slcan
# Dictionaries where the parsing happens out of the instrumentation's sight (from_chars, yaml-cpp).
launch fuzz_cloud_readers 16384 fuzz_cloud_readers -dict=tests/fuzz/fuzz_cloud_readers.dict
launch fuzz_map_node_decoder 65536 fuzz_map_node_decoder
launch fuzz_config_files 8192 fuzz_config_files -dict=tests/fuzz/fuzz_config_files.dict
launch fuzz_csv_readers 8192 fuzz_csv_readers -dict=tests/fuzz/fuzz_csv_readers.dict
for i in "${!jobs[@]}"; do
  wait "${jobs[$i]}" || { tail -20 "$work/${names[$i]}.log"; echo "fuzz: ${names[$i]} failed"; exit 1; }
  tail -5 "$work/${names[$i]}.log"
done
echo "fuzz: ${#targets[@]} targets ran ${seconds} s each without a crash"
