#!/usr/bin/env bash
# Foot skate before and after `anima-bake cleanup` (docs/constraints.md), measured by the
# independent evaluator ../shared/tools/motion_stats.py on glTF exports of both, for the authored
# humanoid's clips and CMU captures (imported at 30 Hz). Not a test: prints a Markdown table.
#
#   tests/bench/constraints_skate.sh [BUILD_DIR] [SHARED_DIR]
set -euo pipefail
build=${1:-build}
shared=${2:-../shared}
bake="$build/bin/anima-bake"
stats="$shared/tools/motion_stats.py"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

metric() {  # FILE CLIP -> "skate_mean contact_fraction penetration_max_cm jerk_mean"
  python3 "$stats" "$1" ${2:+--clip "$2"} --json 2>/dev/null | python3 -c '
import json, sys
d = json.load(sys.stdin); d = d[0] if isinstance(d, list) else d
s = d["skate_cm_per_frame"]["mean"] or 0.0
c = (d["contact_fraction"]["L"] + d["contact_fraction"]["R"]) / 2
print("%.3f %.2f %.2f %.0f" % (s, c, d["penetration_cm"]["max"], d["jerk_mps3"]["mean"]))'
}
row() {  # NAME BEFORE.glb AFTER.glb [CLIP]
  read -r sb cb pb jb < <(metric "$2" "${4:-}")
  read -r sa ca pa ja < <(metric "$3" "${4:-}")
  echo "| $1 | $sb | $sa | $cb / $ca | $pb / $pa | $jb / $ja |"
}

echo "| clip | skate before (cm/frame) | after | contact fraction before / after | max penetration cm before / after | mean jerk m/s³ before / after |"
echo "|---|---|---|---|---|---|"
"$bake" author humanoid -o "$work/h.anpk" >/dev/null
"$bake" cleanup -q "$work/h.anpk" -o "$work/h_clean.anpk"
"$bake" export "$work/h.anpk" -o "$work/h_before.glb" >/dev/null
"$bake" export "$work/h_clean.anpk" -o "$work/h_after.glb" >/dev/null
for clip in walk walk_turn_left_gentle walk_turn_right_sharp run run_turn_left kick jump; do
  row "humanoid $clip" "$work/h_before.glb" "$work/h_after.glb" "$clip"
done
for take in 02_01_walk 09_01_run 07_01_walk 07_04_slow_walk 09_05_run 02_03_run_jog \
            09_12_navigate_walk_fwd_back_sideways 06_10_dribble_90deg_left_turns; do
  src="$shared/motiondata/cmu/cmu_$take.bvh"
  [ -f "$src" ] || { echo "| cmu $take | absent | | | | |"; continue; }
  "$bake" import "$src" --scale 0.056444 --rate 30 -o "$work/c.anpk" >/dev/null
  "$bake" cleanup -q "$work/c.anpk" -o "$work/c_clean.anpk"
  "$bake" export "$work/c.anpk" -o "$work/c_before.glb" >/dev/null
  "$bake" export "$work/c_clean.anpk" -o "$work/c_after.glb" >/dev/null
  row "cmu $take" "$work/c_before.glb" "$work/c_after.glb"
done
