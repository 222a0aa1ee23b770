#!/usr/bin/env bash
# Timed run of `cablescope plot` on a million-row session log (not a test): writes a single-3
# log of N rows at 1 kHz (all columns, T*_sd and chi2/dof included, a note every 50 000 rows,
# poor-fit and failed rows), then times the six SVG figures and the PNG summary, and prints
# the figure sizes.
#   bash benches/plot_million.sh [rows]      (default 1000000)
set -euo pipefail
cd "$(dirname "$0")/.."
rows=${1:-1000000}
cargo build --release --quiet
bin=$PWD/target/release/cablescope
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
log=$work/big.csv

{
  printf 'timestamp,elapsed_s,device_t_s,source,profile,note,d1,d2,d3,T1,T2,T3,T1_sd,T2_sd,T3_sd,'
  printf 'applied_T1,applied_T2,applied_T3,slack,slack_mode,rms_mm,chi2,dof,p_value,status,reason,'
  printf 'tip_x_mm,tip_y_mm,tip_z_mm,tip_x_sd_mm,tip_y_sd_mm,tip_z_sd_mm'
  for p in bend_deg_ plane_deg_ twist_deg_; do for i in 1 2 3 4 5 6 7 8; do printf ',%s%s' "$p" "$i"; done; done
  printf ',solve_us\n'
  awk -v n="$rows" 'BEGIN {
    srand(1);
    for (i = 0; i < n; i++) {
      t = i / 1000.0; ph = t / 60.0;
      a1 = 3 * (1 + sin(ph)) / 2; a2 = 2 * (1 + cos(ph)) / 2; a3 = (i % 200000 < 100000) ? 0 : 1;
      note = (i % 50000 == 25000) ? sprintf("step %d", i / 50000) : "";
      st = "converged"; fit = 1;
      if (i % 997 == 0) st = "poor fit";
      if (i % 4999 == 0) { st = "failed: no slack choice gave a fit"; fit = 0 }
      e = (rand() - 0.5) * 0.05;
      printf "2025-03-01T14:05:09.000Z,%.3f,,demo,single-3,%s,%.6f,%.6f,%.6f,", t, note, \
        5 * sin(ph) + e, -2.5 + 2 * cos(ph) + e, -2.5 + e;
      if (fit) printf "%.6f,%.6f,%.6f,0.05,0.04,0.03,", a1 + e, a2 - e, a3 + e; else printf ",,,,,,";
      printf "%.6f,%.6f,%.6f,2,auto,", a1, a2, a3;
      if (fit) printf "%.6f,%.3f,3,0.5,%s,,%.6f,%.6f,%.6f,0.1,0.1,0.1", 0.015 + e / 5, 2 + 40 * e, st, \
        60 * cos(ph), 40 * sin(ph), 226 + 5 * cos(ph);
      else printf ",,,,%s,no fit,,,,,,", st;
      for (k = 0; k < 24; k++) printf (fit ? ",1.000000" : ",");
      printf ",450\n";
    }
  }'
} >"$log"
printf 'log: %d rows, %s\n' "$rows" "$(du -h "$log" | cut -f1)"

out=$work/figs
mkdir -p "$out"
/usr/bin/time -f "svg (6 figures): %e s wall, %U s user + %S s sys, max RSS %M KiB" "$bin" plot "$log" --profile single-3 --output "$out" >/dev/null
/usr/bin/time -f "png (summary):   %e s wall, %U s user + %S s sys, max RSS %M KiB" "$bin" plot "$log" --profile single-3 --output "$out/big.png" >/dev/null
ls -l "$out" | awk 'NR > 1 { printf "  %-28s %8d bytes\n", $9, $5 }'
