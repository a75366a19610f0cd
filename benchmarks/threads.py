"""BLAS threads: `flexlv reproduce` and the test suite with default threads and with one thread, side by side.

Run from the repository root::

    python benchmarks/threads.py                 # reproduce (with H-infinity) and the README's test command
    python benchmarks/threads.py --quick         # reproduce --no-hinf and tests/ only
    python benchmarks/threads.py --format json

Each case runs in a fresh subprocess under three environments:

* ``default``: the BLAS default (one thread per core) outside flexlv's hot
  paths, flexlv's own policy inside them (``flexlv.threads``, one thread);
* ``FLEXLV_THREADS=0``: flexlv does not limit at all (the behaviour before
  the policy existed);
* ``OPENBLAS_NUM_THREADS=1``: one thread everywhere.

The target of issue 11 is ``default`` within 1.5x of ``OPENBLAS_NUM_THREADS=1``.
Wall times are noisy on a shared machine: give ``--repeat`` > 1 to keep the best.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
ENVS = {
    "default": {},
    "FLEXLV_THREADS=0": {"FLEXLV_THREADS": "0"},
    "OPENBLAS_NUM_THREADS=1": {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"},
}
BLAS_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "FLEXLV_THREADS")


def _env(extra: dict) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in BLAS_VARS}
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    env.update(extra)
    return env


def _run(cmd: list[str], extra: dict, repeat: int, cwd: str) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = subprocess.run(cmd, env=_env(extra), cwd=cwd, capture_output=True, text=True)
        dt = time.perf_counter() - t0
        if r.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
        best = min(best, dt)
    return best


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="reproduce --no-hinf, and tests/ without the notebooks")
    p.add_argument("--repeat", type=int, default=1, help="runs per case (best kept; default 1)")
    p.add_argument("--skip-tests", action="store_true", help="time only reproduce")
    p.add_argument("--format", choices=("table", "json"), default="table")
    args = p.parse_args(argv)
    cases = []
    with tempfile.TemporaryDirectory() as tmp:
        rep = [sys.executable, "-m", "flexlv", "reproduce", "--out", str(pathlib.Path(tmp) / "report")]
        if args.quick:
            rep.append("--no-hinf")
        cases.append(("flexlv reproduce" + (" --no-hinf" if args.quick else ""), rep, tmp))
        if not args.skip_tests:
            # the README's test command: tests, notebooks and doctests on every core (pytest-xdist), one BLAS
            # thread per worker by the repository's conftest.py -- so the environments below differ only in
            # what runs outside the workers (notebook kernels, CLI subprocesses)
            tests = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"]
            if args.quick:
                tests.append("tests")
            cases.append(("python -m pytest" + (" tests" if args.quick else " (README)"), tests, str(ROOT)))
        rows = []
        for name, cmd, cwd in cases:
            times = {}
            for env_name, extra in ENVS.items():
                print(f"... {name} [{env_name}]", file=sys.stderr, flush=True)
                times[env_name] = _run(cmd, extra, args.repeat, cwd)
            rows.append(dict(case=name, **{f"{k}_s": v for k, v in times.items()},
                             default_over_single=times["default"] / times["OPENBLAS_NUM_THREADS=1"],
                             unlimited_over_single=times["FLEXLV_THREADS=0"] / times["OPENBLAS_NUM_THREADS=1"]))
    info = dict(cpus=os.cpu_count(), load_average=os.getloadavg())
    if args.format == "json":
        print(json.dumps({"machine": info, "cases": rows}, indent=2))
        return 0
    sys.path.insert(0, str(ROOT / "src"))
    from flexlv.tables import format_table
    print(format_table(["case", "default (s)", "FLEXLV_THREADS=0 (s)", "OPENBLAS_NUM_THREADS=1 (s)",
                        "default / single", "unlimited / single"],
                       [[r["case"], r["default_s"], r["FLEXLV_THREADS=0_s"], r["OPENBLAS_NUM_THREADS=1_s"],
                         r["default_over_single"], r["unlimited_over_single"]] for r in rows], digits=3))
    print(f"\n{info['cpus']} CPUs, load average {info['load_average'][0]:.2f} at the end (target: default / single <= 1.5)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
