"""The Andersen thermostat's cost: edmd_bench with the thermostat off, at 0.1 and at 1 kick
per disc per mean free time, in alternating order, on core 1.

    python3 bench/andersen_ab.py EDMD_BENCH ROUNDS

Prints the medians (and bests) of collisions/s and events/s of each, and the per-round
median ratios of collisions/s on / off (N = 1e4, packing 0.6, 4 collisions per disc of
equilibration, 100 measured).
"""
import re
import statistics as st
import subprocess
import sys

b, rounds = sys.argv[1], int(sys.argv[2])
base = ["--n", "10000", "--phi", "0.6", "--equil", "4", "--measure", "100"]
conf = {"off": [], "0.1": ["--andersen", "0.1"], "1": ["--andersen", "1"]}
res = {k: {"c": [], "e": []} for k in conf}
for r in range(rounds):
    keys = list(conf) if r % 2 == 0 else list(conf)[::-1]
    for k in keys:
        out = subprocess.run(["taskset", "-c", "1", b, *base, *conf[k], "--seed", str(r % 3 + 1)],
                             check=True, capture_output=True, text=True).stdout
        res[k]["c"].append(float(re.search(r": ([0-9.]+) M coll", out).group(1)))
        res[k]["e"].append(float(re.search(r"([0-9.]+) M events", out).group(1)))
for k in conf:
    c, e = res[k]["c"], res[k]["e"]
    print(f"{k:>4}: collisions/s median {st.median(c):.3f} M (best {max(c):.3f}), events/s median {st.median(e):.3f} M (best {max(e):.3f})")
for k in ("0.1", "1"):
    ratio = st.median([y / x for x, y in zip(res["off"]["c"], res[k]["c"])])
    print(f"on ({k}) / off, collisions/s, per-round median: {ratio:.3f}")
