#!/usr/bin/env bash
# Alternating old/new comparison of two anima-embed binaries on the same packs
# (docs/benchmarks.md, "Runtime: clip sampling and FK"). Per pack and round it runs BASELINE then
# NEW (the order flips every round), and prints each run's "us per character" and, per pack, the
# median of each binary and the ratio new / baseline. Not a test.
#
#   tests/bench/compare_embed.sh BASELINE NEW ROUNDS PACK... [-- EMBED_ARGS...]
#   e.g. tests/bench/compare_embed.sh /work/h-perf-baseline/anima-embed build/bin/anima-embed 3 \
#          /tmp/perf/*.anpk -- --characters 1000
set -euo pipefail
if [ $# -lt 4 ]; then
  echo "usage: $0 BASELINE NEW ROUNDS PACK... [-- EMBED_ARGS...]" >&2
  exit 2
fi
base=$1 new=$2 rounds=$3
shift 3
packs=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do packs+=("$1"); shift; done
[ $# -gt 0 ] && shift
args=("$@")
[[ $rounds =~ ^[1-9][0-9]*$ ]] || { echo "compare_embed.sh: bad ROUNDS '$rounds'" >&2; exit 2; }
for b in "$base" "$new"; do [ -x "$b" ] || { echo "compare_embed.sh: $b is not executable" >&2; exit 2; }; done
run() { "$1" "$2" "${args[@]}" | sed -n 's/.* \([0-9.]*\) us per character\( (1 thread)\)\{0,1\}$/\1/p'; }
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
printf "%-40s %-8s %s\n" pack binary "us/char per round"
for p in "${packs[@]}"; do
  b_runs=() n_runs=()
  for ((r = 0; r < rounds; ++r)); do
    if ((r % 2 == 0)); then b_runs+=("$(run "$base" "$p")"); n_runs+=("$(run "$new" "$p")")
    else n_runs+=("$(run "$new" "$p")"); b_runs+=("$(run "$base" "$p")"); fi
  done
  bm=$(printf "%s\n" "${b_runs[@]}" | median)
  nm=$(printf "%s\n" "${n_runs[@]}" | median)
  printf "%-40s %-8s %s  median %s\n" "$p" baseline "${b_runs[*]}" "$bm"
  printf "%-40s %-8s %s  median %s  ratio %.3f\n" "$p" new "${n_runs[*]}" "$nm" \
    "$(awk -v a="$nm" -v b="$bm" 'BEGIN {print a / b}')"
done
