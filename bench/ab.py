"""Same-run A/B of two edmd_bench binaries on a shared, noisy machine.

    python3 bench/ab.py OLD_BENCH NEW_BENCH REPEATS [edmd_bench options]

Runs alternate in ABBA order with the same seeds; prints for each binary the median, the mean
of the five fastest runs and the best (M collisions/s), and the ratios new/old of medians, of
the top-5 means and the median of per-round ratios. The machine's speed drifts over minutes,
so no single figure settles a change of a few per cent: look for all three agreeing.
"""
import re
import statistics as st
import subprocess
import sys


def main() -> int:
    if len(sys.argv) < 4:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    a, b, rounds, extra = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:]
    res = {"A": [], "B": []}
    for r in range(rounds):
        order = (("A", a), ("B", b)) if r % 2 == 0 else (("B", b), ("A", a))
        for key, binary in order:
            out = subprocess.run([binary, *extra, "--seed", str(r % 3 + 1)], check=True,
                                 capture_output=True, text=True).stdout
            res[key].append(float(re.search(r": ([0-9.]+) M coll", out).group(1)))
    top = {}
    for key in "AB":
        v = sorted(res[key], reverse=True)
        top[key] = sum(v[:5]) / len(v[:5])
        print(f"{key}: median {st.median(v):.3f}  top-5 mean {top[key]:.3f}  best {v[0]:.3f}  "
              f"[{' '.join(f'{x:.2f}' for x in res[key])}]")
    pair = st.median([y / x for x, y in zip(res["A"], res["B"])])
    print(f"B/A: medians {st.median(res['B']) / st.median(res['A']):.3f}, top-5 "
          f"{top['B'] / top['A']:.3f}, per-round median {pair:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
