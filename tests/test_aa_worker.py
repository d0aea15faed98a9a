#!/usr/bin/env python3
"""scripts/aa_worker.py, the Python client of the --batch worker, on tests/worker_program.cpp: a
run gives what subprocess.run gives; a run that exits or crashes gives its status and the next
run gets a new worker; a run past its timeout raises subprocess.TimeoutExpired and the next run
gets a new worker; each environment has a worker of its own. Exits 1 on any failure."""
import argparse
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "scripts"))
import aa_worker  # noqa: E402

FAILED = []


def check(name, ok, detail=""):
    print(f"{'PASS' if ok else 'FAIL'}  {name}{': ' + detail if detail else ''}")
    if not ok:
        FAILED.append(name)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    prog = os.path.join(ap.parse_args().bin, "worker_program")
    run = aa_worker.run
    p = run([prog, "echo", "a", "b"])
    alone = subprocess.run([prog, "echo", "a", "b"], capture_output=True, text=True)
    check("a run gives what the program alone gives",
          (p.returncode, p.stdout, p.stderr) == (alone.returncode, alone.stdout, alone.stderr),
          repr((p.returncode, p.stdout, p.stderr)))
    check("bytes with text=False", run([prog, "echo", "x"], text=False).stdout == b"x\n")
    p = run([prog, "exit", "3"])
    check("exit(3) is the run's status", p.returncode == 3, str(p.returncode))
    p = run([prog, "crash"])
    check("a crash is 128 + SIGSEGV", p.returncode == 139, str(p.returncode))
    p = run([prog, "echo", "next"])
    check("the run after a crash, in a new worker", p.stdout == "next\n", repr(p.stdout))
    try:
        run([prog, "sleep", "30"], timeout=0.5)
        check("a run past its timeout raises TimeoutExpired", False, "returned")
    except subprocess.TimeoutExpired:
        check("a run past its timeout raises TimeoutExpired", True)
    p = run([prog, "echo", "after"], timeout=10)
    check("the run after a timeout, in a new worker", p.stdout == "after\n", repr(p.stdout))
    run([prog, "echo", "x"], env_add={"AA_TEST_WORKER_ENV": "1"})
    check("an environment has a worker of its own", len(aa_worker._WORKERS) == 2,
          str(len(aa_worker._WORKERS)))
    print(f"{'FAILED' if FAILED else 'ok'}: {len(FAILED)} failed")
    return 1 if FAILED else 0


if __name__ == "__main__":
    sys.exit(main())
