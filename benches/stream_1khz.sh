#!/usr/bin/env bash
# Timed throughput run of the headless logger through a real pty (not a test): single-3 at
# 1 kHz and two-6 at 200 Hz for 60 s each from `cablescope fake-device`, then a kill -9 of the
# logger. Prints lines sent vs rows logged, rows not estimated, CPU and memory (RSS every 10 s).
#   bash benches/stream_1khz.sh [seconds]      (default 60)
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-60}
cargo build --release --quiet
bin=$PWD/target/release/cablescope
work=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$work"; }
trap cleanup EXIT

run() { # profile rate
  local profile=$1 rate=$2 lines=$(( $2 * secs )) dir=$work/$1
  mkdir -p "$dir"
  /usr/bin/time -f "%U %S %M" -o "$dir/time" \
    "$bin" stream --port "$dir/dev" --profile "$profile" --log-dir "$dir/logs" --samples "$lines" \
    2>"$dir/stderr" &
  local logger=$!; pids+=("$logger")
  sleep 0.5
  "$bin" fake-device --profile "$profile" --rate "$rate" --lines "$lines" --link "$dir/dev" \
    >/dev/null 2>"$dir/device" &
  local device=$!; pids+=("$device")
  local rss=""
  while kill -0 "$logger" 2>/dev/null; do
    local child; child=$(pgrep -P "$logger" -x cablescope || true)
    if [[ -n "$child" ]]; then rss+=" $(awk '/VmRSS/{print $2}' /proc/"$child"/status 2>/dev/null)"; fi
    sleep 10
  done
  wait "$logger" || true; wait "$device" || true
  local csv; csv=$(ls "$dir"/logs/session-*.csv)
  local rows not_est
  rows=$(($(wc -l <"$csv") - 1))
  not_est=$(grep -c 'not estimated' "$csv" || true)
  read -r user sys maxrss <"$dir/time"
  printf '%-8s %5s Hz %3s s: lines sent %6s, rows logged %6s, not estimated %s, bad %s\n' \
    "$profile" "$rate" "$secs" "$lines" "$rows" "$not_est" "$(wc -l <"${csv%.csv}.errors.log")"
  printf '         logger CPU %.1f s user + %.1f s sys (%.0f%% of one core), max RSS %s KiB, RSS every 10 s (KiB):%s\n' \
    "$user" "$sys" "$(echo "($user + $sys) * 100 / $secs" | bc -l)" "$maxrss" "$rss"
}

run single-3 1000
run two-6 200

# kill -9 in the middle of a stream: every complete row of the CSV must be valid.
dir=$work/kill; mkdir -p "$dir"
"$bin" fake-device --rate 1000 --link "$dir/dev" >/dev/null 2>&1 & pids+=($!)
"$bin" stream --port "$dir/dev" --log-dir "$dir/logs" 2>/dev/null & logger=$!; pids+=("$logger")
sleep 3; kill -9 "$logger"; wait "$logger" 2>/dev/null || true
python3 - "$dir"/logs/session-*.csv <<'PY'
import csv, sys
text = open(sys.argv[1], newline="").read()
complete = text[: text.rfind("\n") + 1]
rows = list(csv.reader(complete.splitlines()))
header, body = rows[0], rows[1:]
bad = [i for i, r in enumerate(body) if len(r) != len(header) or not r[16]]
print(f"kill -9 after 3 s: {len(body)} complete rows, {len(bad)} invalid, "
      f"{len(text) - len(complete)} bytes of a partial last row")
sys.exit(1 if bad else 0)
PY
