"""Validation against deliberately broken engines: every experiment must fail on a plausible bug.

    python validation/mutants.py [--only NN ...] [--list] [--jobs J] [--timeout S] [--keep DIR]

Each ``[[mutant]]`` of ``validation/mutants.toml`` names an experiment (the number of a script
``validation/NN_*.py``), a file of the library, an exact text in it and its broken
replacement, and why the result is a bug. For each, the library's sources (``libedmd/`` and
the top ``CMakeLists.txt``) are copied into a temporary directory, the text is replaced
verbatim, the shared library alone is built (Release), and the experiment runs in quick mode
on it (``EDMD_LIBRARY=<mutant library> python validation/NN_*.py --quick``; pyedmd keeps its
installed header). The mutant is caught when the experiment exits with status 1 after writing
its report with a failed check; any other outcome (status 0, a crash, a traceback, a
timeout) is not. A text that does not occur exactly once in its file fails the entry: the
mutant must stay real as the code moves. Before each run a probe checks that the library
pyedmd loads under that environment is the mutant's.

One line per mutant (caught / NOT caught, seconds, the first failed check or what happened
instead); the exit status is 1 if any mutant was not caught or any entry is broken, else 0.
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
TOML = os.path.join(HERE, "mutants.toml")
#: What the library's build needs: the top CMakeLists.txt (project, version, options) and the
#: library's own tree. Tests, benchmarks and examples are switched off.
LIBRARY_SOURCES = ("CMakeLists.txt", "libedmd")
KEYS = ("experiment", "file", "find", "replace", "why")
CMAKE_OPTIONS = ("-DCMAKE_BUILD_TYPE=Release", "-DEDMD_BUILD_TESTS=OFF",
                 "-DEDMD_BUILD_BENCH=OFF", "-DEDMD_BUILD_EXAMPLES=OFF")

# Run with the environment of an experiment and in validation/, so that the path starts
# there as a script's does: the path of the library pyedmd opened, then every libedmd file
# mapped into the process (where /proc tells).
PROBE = r"""
import os
import common  # noqa: F401  (imports pyedmd as the validation scripts do)
import pyedmd._ffi as f
print(os.path.realpath(f.library_path))
if os.path.exists("/proc/self/maps"):
    with open("/proc/self/maps") as maps:
        for line in maps:
            parts = line.split(None, 5)
            if len(parts) == 6 and os.path.basename(parts[5].strip()).startswith("libedmd"):
                print(os.path.realpath(parts[5].strip()))
"""


class EntryError(ValueError):
    """A mutant entry that cannot be applied (its text is absent or not unique, a key is
    missing, the file is not the library's, the experiment does not exist)."""


def _toml_load(path):
    try:
        import tomllib
    except ImportError:  # Python < 3.11: pyedmd depends on tomli there
        import tomli as tomllib
    with open(path, "rb") as f:
        return tomllib.load(f)


def occurrences(text, sub):
    """How often ``sub`` occurs in ``text``, overlapping occurrences included."""
    count, at = 0, text.find(sub)
    while at >= 0:
        count += 1
        at = text.find(sub, at + 1)
    return count


def script_of(experiment):
    """The validation script of experiment number ``experiment`` ("01" or 1)."""
    try:
        number = int(experiment)
    except (TypeError, ValueError):
        raise EntryError(f"experiment {experiment!r} is not a number") from None
    found = sorted(glob.glob(os.path.join(HERE, f"{number:02d}_*.py")))
    if len(found) != 1:
        raise EntryError(f"experiment {experiment!r}: {len(found)} scripts "
                         f"validation/{number:02d}_*.py, want exactly one")
    return found[0]


def check_entry(entry, repo=REPO):
    """The checked entry: its keys, its script, and its file's text with ``find`` occurring
    exactly once (EntryError otherwise). Returns (script, the line ``find`` starts on)."""
    missing = [k for k in KEYS if not isinstance(entry.get(k), str) or not entry[k]]
    if missing:
        raise EntryError(f"missing or empty {', '.join(missing)} (each a string)")
    extra = sorted(set(entry) - set(KEYS))
    if extra:
        raise EntryError(f"unknown keys {', '.join(extra)}")
    script = script_of(entry["experiment"])
    rel = os.path.normpath(entry["file"])
    if os.path.isabs(rel) or not (rel == "CMakeLists.txt" or rel.startswith("libedmd" + os.sep)):
        raise EntryError(f"file {entry['file']!r} is not one of the library's sources "
                         f"({' or '.join(LIBRARY_SOURCES)}/)")
    path = os.path.join(repo, rel)
    if not os.path.isfile(path):
        raise EntryError(f"file {entry['file']!r} does not exist")
    with open(path, encoding="utf-8") as f:
        text = f.read()
    count = occurrences(text, entry["find"])
    if count != 1:
        raise EntryError(f"its text occurs {count} times in {entry['file']}, want exactly once "
                         "(update the entry to the code as it is now)")
    if entry["replace"] == entry["find"]:
        raise EntryError("replace equals find: that is no mutant")
    line = text[:text.find(entry["find"])].count("\n") + 1
    return script, line


def load(path=TOML):
    """The ``[[mutant]]`` entries of ``path``, in order."""
    data = _toml_load(path)
    extra = sorted(set(data) - {"mutant"})
    if extra:
        raise EntryError(f"{path}: unknown tables {', '.join(extra)} (only [[mutant]])")
    return list(data.get("mutant", []))


def build(entry, work, jobs):
    """Copy the library's sources into ``work``, apply the mutant, build the shared library;
    return its path (a RuntimeError with the build log's tail if it does not build)."""
    src = os.path.join(work, "src")
    os.makedirs(src)
    for name in LIBRARY_SOURCES:
        origin = os.path.join(REPO, name)
        if os.path.isdir(origin):
            shutil.copytree(origin, os.path.join(src, name))
        else:
            shutil.copy2(origin, os.path.join(src, name))
    path = os.path.join(src, entry["file"])
    with open(path, encoding="utf-8") as f:
        text = f.read()
    with open(path, "w", encoding="utf-8") as f:
        f.write(text.replace(entry["find"], entry["replace"], 1))
    out = os.path.join(work, "build")
    log = os.path.join(work, "build.log")
    with open(log, "w") as f:
        ok = subprocess.run(["cmake", "-S", src, "-B", out, *CMAKE_OPTIONS], stdout=f,
                            stderr=subprocess.STDOUT).returncode == 0 and \
            subprocess.run(["cmake", "--build", out, "--target", "edmd", "-j", str(jobs)],
                           stdout=f, stderr=subprocess.STDOUT).returncode == 0
    if not ok:
        with open(log) as f:
            tail = f.read().strip().splitlines()[-5:]
        raise RuntimeError("the mutant does not build: " + " | ".join(tail))
    for pattern in ("libedmd.so", "libedmd.dylib", "edmd.dll"):
        found = glob.glob(os.path.join(out, "libedmd", pattern)) or \
            glob.glob(os.path.join(out, "**", pattern), recursive=True)
        if found:
            return found[0]
    raise RuntimeError(f"the build left no shared library in {out}")


def probe(env, library):
    """Check that pyedmd, imported as the validation scripts import it, loads ``library``."""
    p = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True,
                       text=True, timeout=120, cwd=HERE)
    want = os.path.realpath(library)
    lines = p.stdout.split()
    if p.returncode != 0 or not lines:
        err = p.stderr.strip().splitlines()
        raise RuntimeError(f"pyedmd does not load the mutant: {err[-1] if err else p.returncode}")
    if lines[0] != want or any(path != want for path in lines[1:]):
        raise RuntimeError(f"pyedmd loads {sorted(set(lines))}, not the mutant {want}")


def run_experiment(script, env, out, timeout):
    """Run ``script --quick``; return (exit status or None on timeout, stderr's tail)."""
    cmd = [sys.executable, script, "--quick", "--out", out]
    with open(os.path.join(out + ".log"), "w") as log:
        proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.PIPE, text=True,
                                cwd=REPO, start_new_session=True)
        try:
            _, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)  # the script and its pool workers
            proc.communicate()
            return None, ""
    return proc.returncode, err


def verdict(script, status, err, out):
    """(caught, what happened) of one run."""
    key = os.path.splitext(os.path.basename(script))[0]
    report = os.path.join(out, key + ".json")
    if status is None:
        return False, "timed out"
    if status < 0:
        return False, f"crashed: {signal.Signals(-status).name}"
    if status == 0:
        return False, "every check passed"
    tail = err.strip().splitlines()
    if status != 1 or not os.path.isfile(report):
        return False, (f"exit status {status} without a report"
                       + (f": {tail[-1]}" if tail else ""))
    with open(report) as f:
        data = json.load(f)
    failed = [c["name"] for c in data.get("checks", []) if not c.get("passed")]
    if data.get("passed") or not failed:
        return False, "exit status 1, but its report has no failed check"
    more = f" (+{len(failed) - 1} more)" if len(failed) > 1 else ""
    return True, f"failed: {failed[0]}{more}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--file", default=TOML, help="the mutant list (default validation/mutants.toml)")
    ap.add_argument("--only", nargs="+", metavar="NN",
                    help="only the mutants of these experiments (numbers)")
    ap.add_argument("--list", action="store_true", help="check and list the entries, run nothing")
    ap.add_argument("--jobs", type=int, default=2, help="parallel jobs of each build (default 2)")
    ap.add_argument("--timeout", type=float, default=300.0,
                    help="seconds an experiment may take on a mutant (default 300)")
    ap.add_argument("--keep", metavar="DIR",
                    help="keep each mutant's sources, build and output under DIR")
    args = ap.parse_args(argv)
    entries = load(args.file)
    if args.only:
        wanted = {int(x) for x in args.only}
        entries = [e for e in entries if str(e.get("experiment", "")).isdigit()
                   and int(e["experiment"]) in wanted]
    if not entries:
        print("mutants: no entries", file=sys.stderr)
        return 1
    failures = 0
    top = args.keep or tempfile.mkdtemp(prefix="edmd-mutants-")
    os.makedirs(top, exist_ok=True)
    t_all = time.perf_counter()
    try:
        for k, entry in enumerate(entries, 1):
            t0 = time.perf_counter()
            name = f"{entry.get('experiment', '?')} {entry.get('file', '?')}"
            try:
                script, line = check_entry(entry)
            except EntryError as exc:
                failures += 1
                print(f"BROKEN       {name}: {exc}", flush=True)
                continue
            name = f"{os.path.basename(script)[:2]} {entry['file']}:{line}"
            if args.list:
                print(f"ok           {name}  {entry['why']}", flush=True)
                continue
            work = os.path.join(top, f"mutant{k:02d}")
            shutil.rmtree(work, ignore_errors=True)
            os.makedirs(work)
            env = dict(os.environ, MPLBACKEND="Agg")
            try:
                env["EDMD_LIBRARY"] = build(entry, work, args.jobs)
                probe(env, env["EDMD_LIBRARY"])
            except (RuntimeError, subprocess.TimeoutExpired) as exc:
                failures += 1
                print(f"BROKEN       {name} ({time.perf_counter() - t0:.1f} s): {exc}",
                      flush=True)
                continue
            out = os.path.join(work, "out")
            status, err = run_experiment(script, env, out, args.timeout)
            caught, what = verdict(script, status, err, out)
            failures += not caught
            print(f"{'caught' if caught else 'NOT caught':12s} {name} "
                  f"({time.perf_counter() - t0:.1f} s): {entry['why']} -- {what}", flush=True)
    finally:
        if not args.keep:
            shutil.rmtree(top, ignore_errors=True)
    print(f"mutants: {len(entries) - failures} of {len(entries)} caught in "
          f"{time.perf_counter() - t_all:.0f} s" if not args.list else
          f"mutants: {len(entries) - failures} of {len(entries)} entries apply")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
