#!/bin/bash
# Same-run A/B of two edmd_bench binaries on this noisy machine: runs alternate A, B with
# the same seeds; prints medians, bests and the median of the per-pair ratios B/A.
#   bash bench/ab.sh OLD_BENCH NEW_BENCH 16 --n 10000 --phi 0.6 --measure 4
if [ $# -lt 3 ]; then
  echo "usage: $0 OLD_BENCH NEW_BENCH REPEATS [edmd_bench options]" >&2
  exit 2
fi
A=$1; B=$2; R=$3; shift 3
for r in $(seq $R); do
  for x in A B; do
    bin=${!x}
    v=$($bin "$@" --seed $((r % 3 + 1)) | sed -E 's/.*: ([0-9.]+) M coll.*/\1/')
    echo "$x $v"
  done
done | python3 -c '
import sys, statistics as st
d={}
for l in sys.stdin:
    k,v=l.split(); d.setdefault(k,[]).append(float(v))
for k in sorted(d): print(k, "median %.3f best %.3f" % (st.median(d[k]), max(d[k])), " ".join("%.2f"%x for x in d[k]))
r=[b/a for a,b in zip(d["A"],d["B"])]
print("B/A per pair: median %.3f" % st.median(r))
'
