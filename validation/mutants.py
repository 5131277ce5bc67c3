"""Validation against deliberately broken engines: every experiment must fail on a plausible bug.

    python validation/mutants.py [--only NN|TEST ...] [--list] [--jobs J] [--timeout S] [--keep DIR]

Each ``[[mutant]]`` of ``validation/mutants.toml`` names an experiment (the number of a script
``validation/NN_*.py``), a file of the library, an exact text in it and its broken
replacement, and why the result is a bug. For each, the library's sources (``libedmd/`` and
the top ``CMakeLists.txt``) are copied into a temporary directory, the text is replaced
verbatim, the shared library alone is built (Release, with the entry's ``options`` added:
CMake switches of the project such as ``-DEDMD_CHECK_INVARIANTS=ON``), and the experiment
runs in quick mode on it (``EDMD_LIBRARY=<mutant library> python validation/NN_*.py
--quick``; pyedmd keeps its installed header). The mutant is caught when the experiment exits
with status 1 after writing its report with a failed check; any other outcome (status 0, a
crash, a traceback, a timeout) is not. An entry may name a ``test`` instead (a file of
tests/python, for a bug that the engine's own checks must catch rather than an experiment):
pytest runs it on the mutant, which is caught when a test fails with the entry's ``expect``
text in pytest's output (the error that must catch it), and not when every test passes or
they fail otherwise. A text that does not occur exactly once in its file fails the entry: the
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
import re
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
KEYS = ("file", "find", "replace", "why")
#: What an entry runs on its mutant: exactly one of these.
TARGETS = ("experiment", "test")
#: Optional keys: CMake options of the build (a list); with ``test``, the text its failure
#: must show (required there).
OPTIONAL = ("options", "expect")
OPTION = re.compile(r"-DEDMD_[A-Z0-9_]+=(ON|OFF)")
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


def test_path(test, repo=REPO):
    """The path of test file ``test`` (tests/python/test_*.py, relative to the repository)."""
    rel = os.path.normpath(test)
    folder, name = os.path.split(rel)
    path = os.path.join(repo, rel)
    if folder != os.path.join("tests", "python") or not re.fullmatch(r"test_\w+\.py", name) \
            or not os.path.isfile(path):
        raise EntryError(f"test {test!r} is no file tests/python/test_*.py")
    return path


def check_entry(entry, repo=REPO):
    """The checked entry: its keys, its script or test, and its file's text with ``find``
    occurring exactly once (EntryError otherwise). Returns (script or test, the line ``find``
    starts on)."""
    missing = [k for k in KEYS if not isinstance(entry.get(k), str) or not entry[k]]
    if missing:
        raise EntryError(f"missing or empty {', '.join(missing)} (each a string)")
    extra = sorted(set(entry) - set(KEYS) - set(TARGETS) - set(OPTIONAL))
    if extra:
        raise EntryError(f"unknown keys {', '.join(extra)}")
    targets = [k for k in TARGETS if k in entry]
    if len(targets) != 1:
        raise EntryError("name exactly one of experiment or test")
    options = entry.get("options", [])
    if not isinstance(options, list) or not all(
            isinstance(o, str) and OPTION.fullmatch(o) for o in options):
        raise EntryError("options must be a list of -DEDMD_NAME=ON or =OFF")
    if "test" in entry:
        if not isinstance(entry.get("expect"), str) or not entry["expect"]:
            raise EntryError("a test entry needs expect: the text of the error that catches it")
        script = test_path(str(entry["test"]), repo)
    elif "expect" in entry:
        raise EntryError("expect belongs to test entries (an experiment's report judges)")
    else:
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
        ok = subprocess.run(["cmake", "-S", src, "-B", out, *CMAKE_OPTIONS,
                             *entry.get("options", [])], stdout=f,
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


def run_test(test, env, out, timeout):
    """Run pytest on ``test``; return (exit status or None on timeout, its output)."""
    cmd = [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", test]
    os.makedirs(out, exist_ok=True)
    log = os.path.join(out, "pytest.log")
    with open(log, "w") as f:
        proc = subprocess.Popen(cmd, env=env, stdout=f, stderr=subprocess.STDOUT, cwd=REPO,
                                start_new_session=True)
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            return None, ""
    with open(log) as f:
        return proc.returncode, f.read()


def _unfailed(status, passed):
    """The verdict of a run that timed out (status None), crashed or passed (``passed`` says
    how), else None: it failed, and its output decides."""
    if status is None:
        return False, "timed out"
    if status < 0:
        return False, f"crashed: {signal.Signals(-status).name}"
    if status == 0:
        return False, passed
    return None


def pytest_verdict(status, output, expect):
    """(caught, what happened) of one pytest run that must fail showing ``expect``."""
    early = _unfailed(status, "every test passed")
    if early:
        return early
    if status != 1:
        return False, f"pytest exit status {status} (no test failed: an error of pytest)"
    lines = [ln for ln in output.splitlines() if expect in ln]
    if not lines:
        return False, f"a test failed, but not with {expect!r}"
    return True, "failed: " + lines[0].strip()[:200]


def verdict(script, status, err, out):
    """(caught, what happened) of one run."""
    key = os.path.splitext(os.path.basename(script))[0]
    report = os.path.join(out, key + ".json")
    early = _unfailed(status, "every check passed")
    if early:
        return early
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
    ap.add_argument("--only", nargs="+", metavar="NN|TEST",
                    help="only the mutants of these experiments (numbers) or tests "
                         "(file names, e.g. test_invariants.py)")
    ap.add_argument("--list", action="store_true", help="check and list the entries, run nothing")
    ap.add_argument("--jobs", type=int, default=2, help="parallel jobs of each build (default 2)")
    ap.add_argument("--timeout", type=float, default=300.0,
                    help="seconds an experiment may take on a mutant (default 300)")
    ap.add_argument("--keep", metavar="DIR",
                    help="keep each mutant's sources, build and output under DIR")
    args = ap.parse_args(argv)
    entries = load(args.file)
    if args.only:
        numbers = {int(x) for x in args.only if x.isdigit()}
        names = {x for x in args.only if not x.isdigit()}
        entries = [e for e in entries if (str(e.get("experiment", "")).isdigit()
                                          and int(e["experiment"]) in numbers)
                   or os.path.basename(str(e.get("test", ""))) in names]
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
            label = os.path.basename(script)[:2] if "experiment" in entry else \
                os.path.relpath(script, REPO)
            name = f"{label} {entry['file']}:{line}"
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
            if "test" in entry:
                status, output = run_test(script, env, out, args.timeout)
                caught, what = pytest_verdict(status, output, entry["expect"])
            else:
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
