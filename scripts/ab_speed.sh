#!/bin/bash
# A/B wall time of two unidiff_grasp builds on one task, runs alternated so
# that the machine's drifting speed hits both alike.
#   scripts/ab_speed.sh TASK OLD_BUILD_DIR NEW_BUILD_DIR [RUNS]
set -euo pipefail
if [ $# -lt 3 ]; then echo "usage: $0 TASK OLD_BUILD_DIR NEW_BUILD_DIR [RUNS]" >&2; exit 2; fi
task=$1; old=$2; new=$3; runs=${4:-6}
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for i in $(seq "$runs"); do
  for b in "$old" "$new"; do
    s=$(date +%s.%N); "$b/unidiff_grasp" --task "$task" --out "$out" --quiet; e=$(date +%s.%N)
    echo "$b $s $e"
  done
done | awk '{d = $3 - $2; t[$1] = t[$1] " " sprintf("%.2f", d); s[$1] += d; n[$1]++}
            END {for (k in t) printf "%s: mean %.2f s (%s )\n", k, s[k] / n[k], t[k]}'
