#!/usr/bin/env python3
"""Mutation run: each mutant of mutants.py applied in turn to a clean copy
of this tree (a git worktree of HEAD), built incrementally and run against
the suite; prints each mutant's fate and the score.

    python3 tests/mutation/run.py [--only NAME,...] [--keep DIR]

The suite is CTest less the Rust binding (its build.rs compiles its own
copy of the library), the install test and the fuzz regressions: the C
tests, the CLI and library suites against SciPy and the reference readers,
the Python binding's suite on the package this tree builds, and the
stability cases.  A mutant is killed when a test fails, stillborn when it
does not build (not counted).  Outside CI, like the benchmarks.
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mutants import MUTANTS  # noqa: E402

EXCLUDE = "rust_binding|install|fuzz_regress"


def sh(cmd, cwd, log):
    with open(log, "a") as f:
        f.write(f"$ {' '.join(cmd)}\n")
        f.flush()
        return subprocess.run(cmd, cwd=cwd, stdout=f, stderr=subprocess.STDOUT).returncode


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.abspath(os.path.join(here, "..", ".."))
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", default="")
    ap.add_argument("--keep", default="")
    a = ap.parse_args()
    chosen = [m for m in MUTANTS if not a.only or m[0] in a.only.split(",")]
    work = a.keep or tempfile.mkdtemp(prefix="splinecast-mutation-")
    tree = os.path.join(work, "tree")
    log = os.path.join(work, "log.txt")
    if not os.path.isdir(tree):
        subprocess.run(["git", "-C", root, "worktree", "add", "--detach", tree, "HEAD"],
                       check=True, stdout=subprocess.DEVNULL)
    build = os.path.join(tree, "build")
    py = sys.executable
    if sh(["cmake", "-S", ".", "-B", "build", "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
           f"-DPython3_EXECUTABLE={py}", f"-DPython_EXECUTABLE={py}"], tree, log) or \
            sh(["cmake", "--build", "build"], tree, log):
        sys.exit(f"the unmutated tree does not build (see {log})")
    if sh(["ctest", "-j2", "-E", EXCLUDE], build, log):
        sys.exit(f"the unmutated tree fails its suite (see {log})")
    fates = []
    for name, rel, old, new in chosen:
        path = os.path.join(tree, rel)
        text = open(path).read()
        if text.count(old) != 1:
            fates.append((name, "bad mutant", f"found {text.count(old)} times"))
            print(f"{name:22s} bad mutant: its text is found {text.count(old)} times", flush=True)
            continue
        t0 = time.time()
        open(path, "w").write(text.replace(old, new))
        try:
            if sh(["cmake", "--build", "build"], tree, log):
                fate = "stillborn"
            elif sh(["ctest", "-j2", "-E", EXCLUDE], build, log):
                fate = "killed"
            else:
                fate = "SURVIVED"
        finally:
            open(path, "w").write(text)
        fates.append((name, fate, f"{time.time() - t0:.0f} s"))
        print(f"{name:22s} {fate:10s} {rel} ({time.time() - t0:.0f} s)", flush=True)
    sh(["cmake", "--build", "build"], tree, log)  # back to the clean build
    counted = [f for f in fates if f[1] in ("killed", "SURVIVED")]
    killed = sum(f[1] == "killed" for f in counted)
    print(f"\nmutants: {len(fates)}, killed {killed}, survived {len(counted) - killed}, "
          f"stillborn or bad {len(fates) - len(counted)}; score "
          f"{100.0 * killed / max(1, len(counted)):.1f}% (log: {log})")
    print("survivors: " + (", ".join(f[0] for f in counted if f[1] == "SURVIVED") or "none"))
    if not a.keep:
        subprocess.run(["git", "-C", root, "worktree", "remove", "--force", tree],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
