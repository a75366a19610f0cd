"""Mutation testing of flexlv's numerical core with mutmut (issue 16; slow, not part of CI).

The configuration is ``[tool.mutmut]`` in pyproject.toml: the files to mutate, the in-process test
selection and the pytest options.  This script copies the repository's ``src``, ``tests``,
``conftest.py`` and ``pyproject.toml`` to a scratch directory (so that mutmut's ``mutants/`` tree never
lands in the checkout), restricts ``only_mutate`` to the chosen modules, runs ``mutmut run`` there under
``nice -n 19`` and writes every surviving mutant (module, line, diff) to a JSON file.  Survivors judged
equivalent are listed, with their reason, in ``benchmarks/mutation-equivalent.json`` and in
docs/mutation.md; any other survivor is *unexplained*.

Usage::

    python benchmarks/mutation.py                       # the whole core (about 20 min on 2 cores)
    python benchmarks/mutation.py --modules element,trajectory
    python benchmarks/mutation.py --list                # the module names and their files
    python benchmarks/mutation.py --modules cms --workdir DIR --report-only --recheck
                                                        # apply each survivor against the whole selection

``--recheck`` exists because mutmut's "survived" is not always right: mutmut runs, for each mutant, only
the tests its coverage stats link to the mutated function, and a test that reuses a model built by an
earlier test (a module-scoped fixture) is not linked.  The recheck runs every survivor against the
module's whole test selection, as of the checkout (the tests are copied into the run's ``mutants/`` tree
first), and counts a failure there as a kill, naming the first failing test.

Exit codes: 0 every mutant killed or explained, 1 unexplained survivors (or mutants not run to a
verdict), 2 usage error or mutmut failure.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OUT = ROOT / "benchmarks" / "mutation-survivors.json"
EQUIVALENT_FILE = ROOT / "benchmarks" / "mutation-equivalent.json"
# one file of judged-equivalent mutants per module as well (mutation-equivalent-<module>.json), so that each
# module's triage has one writer
EQUIVALENT_GLOB = "mutation-equivalent*.json"

# short name -> (the only_mutate globs of that part of the core, the tests that exercise it).  Each run uses
# the union of its modules' tests, not pyproject's whole selection: mutmut runs every test that touches a
# mutated function, so a narrow, fast selection is what keeps a run within minutes on a shared machine.
MODULES = {
    "element": (["src/flexlv/fem/element.py"],
                ["test_element", "test_fem", "test_closed_forms", "test_mutation_kills_element"]),
    "assembly": (["src/flexlv/fem/assembly.py"],
                 ["test_fem", "test_element", "test_segments", "test_closed_forms", "test_mutation_kills_assembly"]),
    "cms": (["src/flexlv/cms/*.py"],
            ["test_cms", "test_cb_textbook", "test_dc_explicit", "test_registry", "test_mutation_kills_cms"]),
    "plant": (["src/flexlv/plant.py", "src/flexlv/pitch_plant.py"],
              ["test_plant", "test_mutation_kills_plant", "test_mutation_kills_modal_response"]),
    "modal_response": (["src/flexlv/modal_response.py"],
                       ["test_modal_response", "test_mutation_kills_modal_response"]),
    "trajectory": (["src/flexlv/trajectory.py"], ["test_trajectory", "test_mutation_kills_trajectory"]),
    # the attitude autopilot of the list; margin_plots.py draws figures (not numerics) and the
    # newer autopilot modules have their own entries below, with their own tests
    "attitude": (["src/flexlv/autopilot/actuator.py", "src/flexlv/autopilot/closed_loop.py",
                  "src/flexlv/autopilot/design.py", "src/flexlv/autopilot/filters.py",
                  "src/flexlv/autopilot/margins.py"],
                 ["test_attitude", "test_response", "test_mutation_kills_attitude",
                  "test_mutation_kills_attitude_margins"]),
    # the newer physics modules (issue 16: "and the new physics modules as they land")
    "loop_margins": (["src/flexlv/autopilot/loop_margins.py"], ["test_loop_margins", "test_attitude"]),
    "schedule": (["src/flexlv/autopilot/schedule.py"], ["test_schedule", "test_mutation_kills_schedule_margins"]),
    "load_relief": (["src/flexlv/autopilot/load_relief.py"], ["test_maxq"]),
    "loads": (["src/flexlv/loads.py"], ["test_loads", "test_maxq", "test_mutation_kills_loads_history",
                                        "test_mutation_kills_loads_convergence"]),
    "coefficient_plant": (["src/flexlv/coefficient_plant.py"], ["test_coefficient_plant"]),
    "aeroelastic": (["src/flexlv/aeroelastic.py"], ["test_aeroelastic", "test_mutation_kills_aeroelastic_flight"]),
    # the vehicle in flight (issue 14) and the air (issue 15); the plot modules draw figures, not numerics
    "propellant": (["src/flexlv/vehicle/propellant.py", "src/flexlv/flight/depletion.py"],
                   ["test_propellant", "test_variable_mass_ascent", "test_flight_models"]),
    "tracking": (["src/flexlv/flight/tracking.py"], ["test_mode_tracking", "test_flight_models"]),
    "frozen": (["src/flexlv/flight/frozen.py"], ["test_flight_models", "test_mode_tracking"]),
    "ltv": (["src/flexlv/flight/ltv.py"], ["test_ltv_response", "test_flight_responses"]),
    "direct": (["src/flexlv/flight/direct.py"], ["test_direct_response"]),
    "flight_responses": (["src/flexlv/flight/responses.py"],
                         ["test_flight_responses", "test_flight_study", "test_mutation_kills_flight_responses_plots",
                          "test_mutation_kills_flight_responses_closed_loop",
                          "test_mutation_kills_flight_responses_direct"]),
    "atmosphere": (["src/flexlv/aero/atmosphere.py"], ["test_atmosphere", "test_drag"]),
    "aero_distribution": (["src/flexlv/aero/distribution.py", "src/flexlv/vehicle/aero.py"],
                          ["test_aero_distribution", "test_aeroelastic"]),
    "wind": (["src/flexlv/aero/wind.py"], ["test_wind"]),
}


# mutmut's status words, grouped into the counts this script reports
KILLED = {"killed", "caught by type check", "killed on recheck"}
SURVIVED = {"survived"}
TIMEOUT = {"timeout"}
NO_TESTS = {"no tests"}
NOT_CHECKED = {"not checked"}  # an interrupted run


COUNTS = ("mutants", "killed", "recheck_kills", "survived", "no_tests", "timeout", "not_checked", "other")


class MutationError(Exception):
    """A usage or tool failure (exit code 2)."""


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="modules: " + ", ".join(MODULES))
    p.add_argument("--modules", default="all",
                   help="comma-separated subset of: " + ", ".join(MODULES) + " (default: all)")
    p.add_argument("--max-children", type=int, default=2, help="parallel mutant runs (default 2)")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT,
                   help=f"survivor report, JSON (default {DEFAULT_OUT.relative_to(ROOT)})")
    p.add_argument("--workdir", type=Path, default=None,
                   help="scratch directory for the copy (default: a new temporary directory, removed after)")
    p.add_argument("--report-only", action="store_true",
                   help="do not run mutmut: report the results already in --workdir (e.g. of an interrupted run)")
    p.add_argument("--recheck", action="store_true",
                   help="apply every survivor not judged equivalent against the module's whole test selection "
                        "(mutmut runs only the tests its coverage links to a function); a failure is a kill")
    p.add_argument("--names", default="",
                   help="with --recheck: only these mutants (comma-separated names), e.g. after writing a kill test")
    p.add_argument("--list", action="store_true", help="print the module names and their files, then exit")
    return p.parse_args(argv)


def chosen_modules(spec: str) -> list[str]:
    names = list(MODULES) if spec.strip() == "all" else [s.strip() for s in spec.split(",") if s.strip()]
    unknown = [n for n in names if n not in MODULES]
    if unknown or not names:
        raise MutationError(f"--modules: unknown module(s) {unknown or spec!r}; choose from {', '.join(MODULES)}"
                            " or 'all'")
    return names


def tests_of(names: list[str]) -> list[str]:
    """The test files of these modules: their MODULES lists, and ``test_mutation_kills_<module>.py`` where it exists.

    The kill files come first, so that a recheck stops at the test written for a mutant (pytest -x) before the
    slower general tests.
    """
    listed = [f"tests/{t}.py" for n in names for t in MODULES[n][1]]
    kills = [f"tests/test_mutation_kills_{n}.py" for n in names if (ROOT / f"tests/test_mutation_kills_{n}.py").exists()]
    ordered = list(dict.fromkeys(kills + listed))
    missing = [t for t in ordered if not (ROOT / t).exists()]
    if missing:
        raise MutationError(f"benchmarks/mutation.py MODULES names missing test files: {', '.join(missing)}")
    return [t for t in ordered if "mutation_kills" in t] + [t for t in ordered if "mutation_kills" not in t]


def child_env(**extra: str) -> dict[str, str]:
    """The environment of mutmut and of rechecks: no PYTHONPATH (the root conftest sets the path), one BLAS thread."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["OPENBLAS_NUM_THREADS"] = "1"
    env.update(extra)
    return env


def module_of(file_glob_hit: str) -> str:
    for name, (globs, _) in MODULES.items():
        for g in globs:
            if Path(file_glob_hit).match(g):
                return name
    return "?"


def prepare_copy(work: Path, names: list[str]) -> None:
    for item in ("src", "tests", "docs"):  # docs: tests check the documented examples (docs/aerodynamics.md)
        shutil.copytree(ROOT / item, work / item, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    for item in ("conftest.py", "pyproject.toml"):
        shutil.copy2(ROOT / item, work / item)
    text = (work / "pyproject.toml").read_text()
    globs = [g for n in names for g in MODULES[n][0]]
    tests = tests_of(names)
    for key, value in (("only_mutate", globs), ("pytest_add_cli_args_test_selection", tests)):
        text, n_subs = re.subn(rf"(?ms)^{key} = \[.*?^\]", f"{key} = " + json.dumps(value), text)
        if n_subs != 1:
            raise MutationError(f"pyproject.toml: [tool.mutmut] has no multi-line '{key} = [...]' list to restrict")
    (work / "pyproject.toml").write_text(text)


def run_mutmut(work: Path, max_children: int) -> float:
    env = child_env()
    cmd = ["nice", "-n", "19", MUTMUT, "run", "--max-children", str(max_children)]
    t0 = time.perf_counter()
    with open(work / "mutmut-run.log", "w") as log:
        rc = subprocess.call(cmd, cwd=work, env=env, stdout=log, stderr=subprocess.STDOUT)
    if rc != 0:
        tail = (work / "mutmut-run.log").read_text()[-2000:]
        raise MutationError(f"mutmut run failed (exit {rc}) in {work}:\n{tail}")
    return time.perf_counter() - t0


def equivalents() -> dict[str, str]:
    """Every mutant judged equivalent, with its reason, from benchmarks/mutation-equivalent*.json."""
    found: dict[str, str] = {}
    for path in sorted(EQUIVALENT_FILE.parent.glob(EQUIVALENT_GLOB)):
        try:
            table = json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            raise MutationError(f"{path.relative_to(ROOT)}: not valid JSON ({exc}); fix the file") from exc
        if not isinstance(table, dict) or not all(isinstance(v, str) and v for v in table.values()):
            raise MutationError(f"{path.relative_to(ROOT)}: must map each mutant name to its reason (a string)")
        found.update(table)
    return found


RECHECK_FILE = "recheck.json"
# the mutmut next to this interpreter (a venv's), else the one on PATH
MUTMUT = (str(Path(sys.executable).with_name("mutmut")) if Path(sys.executable).with_name("mutmut").exists()
          else shutil.which("mutmut") or "mutmut")


def recorded_kills(work: Path) -> dict[str, str]:
    """The kills earlier rechecks recorded in ``<work>/recheck.json``: {mutant: first failing test}."""
    path = work / RECHECK_FILE
    return json.loads(path.read_text()) if path.exists() else {}


def recheck(work: Path, mutants: list[str], tests: list[str], max_children: int,
            killed: dict[str, str]) -> dict[str, str]:
    """Apply each mutant against the whole selection ``tests``; add its kills to ``killed`` and return it.

    ``killed`` (the recorded kills) is written back to ``<work>/recheck.json`` after every kill (a kill stays a
    kill while tests are only added), so an interrupted recheck continues; a survivor is always run again.
    """
    from concurrent.futures import ThreadPoolExecutor

    mutated = work / "mutants"
    # the checkout's tests (with kill tests written after the run) replace the run's copy; tests are never mutated
    shutil.rmtree(mutated / "tests", ignore_errors=True)
    shutil.copytree(ROOT / "tests", mutated / "tests", ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    shutil.copy2(ROOT / "conftest.py", mutated / "conftest.py")
    todo = [m for m in mutants if m not in killed]
    # --tb=line: pytest renders a traceback through the mutated module (every mutant inline) in ~4 s, most of a
    # kill's time; the verdict needs only the FAILED line of the summary (measured: 7.4 s -> 3.8 s per kill, loads)
    cmd = ["nice", "-n", "19", sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:xdist", "-p", "no:cacheprovider",
           "-o", "addopts=", "--timeout=300", "--tb=line", *tests]

    def run(mutant: str) -> tuple[str, str | None]:
        env = child_env(MUTANT_UNDER_TEST=mutant)
        try:
            out = subprocess.run(cmd, check=False, cwd=mutated, env=env, capture_output=True, text=True, timeout=1200)
        except subprocess.TimeoutExpired:
            return mutant, "timeout (whole selection over 20 min)"
        if out.returncode == 0:
            return mutant, None
        hit = re.search(r"^(?:FAILED|ERROR) (\S+)", out.stdout, re.MULTILINE)
        return mutant, hit.group(1) if hit else f"pytest exit {out.returncode}"

    with ThreadPoolExecutor(max_children) as pool:
        for k, (mutant, verdict) in enumerate(pool.map(run, todo), 1):
            print(f"  recheck {k}/{len(todo)} {mutant}: {verdict or 'survives the whole selection'}", flush=True)
            if verdict:
                killed[mutant] = verdict
                (work / RECHECK_FILE).write_text(json.dumps(killed, indent=1) + "\n")
    return killed


def statuses(work: Path) -> dict[str, str]:
    out = subprocess.run([MUTMUT, "results", "--all", "true"], cwd=work,
                         capture_output=True, text=True, check=True).stdout
    result = {}
    for line in out.splitlines():
        m = re.match(r"\s*(\S+__mutmut_\d+): (.+)$", line)
        if m:
            result[m.group(1)] = m.group(2).strip()
    return result


def source_file(mutant: str) -> str:
    dotted = mutant.rsplit(".", 1)[0]  # flexlv.fem.element.x_func__mutmut_3 -> flexlv.fem.element
    path = "src/" + dotted.replace(".", "/")
    return path + ".py" if (ROOT / (path + ".py")).exists() else path + "/__init__.py"


_DIFFS_SCRIPT = """
import json, sys
import mutmut.__main__ as m
names = json.load(sys.stdin)
json.dump({n: m.get_diff_for_mutant(n) for n in names}, sys.stdout)
"""


def diffs_of(work: Path, mutants: list[str]) -> dict[str, str]:
    """mutmut's diff of each mutant (the one mutated function), computed in one process.

    ``mutmut show`` per mutant starts a process each time (about 2 s under load: 14 min for 428 survivors);
    one process calling the same mutmut function takes seconds.
    """
    if not mutants:
        return {}
    out = subprocess.run([sys.executable, "-c", _DIFFS_SCRIPT], input=json.dumps(mutants), cwd=work,
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)


def line_of(path: str, mutant: str, diff: str) -> int | None:
    """The line in the original file of the first changed line of the mutant.

    mutmut's diff is of the one mutated function, numbered from its ``def`` line (line 1).
    """
    name = mutant.rsplit(".", 1)[1].rsplit("__mutmut_", 1)[0]  # x_func or xǁClassǁmethod
    parts = name.split("ǁ")
    cls, func = (parts[1], parts[2]) if len(parts) == 3 else (None, name[2:])
    lines = (ROOT / path).read_text().splitlines()
    start = 0
    if cls is not None:
        hits = [i for i, ln in enumerate(lines) if re.match(rf"class {re.escape(cls)}\b", ln)]
        start = hits[0] if hits else 0
    defs = [i for i, ln in enumerate(lines) if i >= start and re.match(rf"\s*(async\s+)?def {re.escape(func)}\b", ln)]
    hunk = re.search(r"^@@ -(\d+)", diff, re.MULTILINE)
    if not defs or not hunk:
        return None
    body = diff[hunk.end():].splitlines()[1:]
    offset = next((k for k, ln in enumerate(l for l in body if not l.startswith("+")) if ln.startswith("-")), 0)
    return defs[0] + int(hunk.group(1)) + offset


def main(argv=None) -> int:
    args = parse_args(argv)
    if args.list:
        for n, (g, t) in MODULES.items():
            print(f"{n:15s} {' '.join(g)}\n{'':15s} tests: {' '.join(t)}")
        return 0
    try:
        names = chosen_modules(args.modules)
        if args.max_children < 1:
            raise MutationError("--max-children must be >= 1")
        if args.names and not args.recheck:
            raise MutationError("--names only selects mutants for --recheck; add --recheck")
        if args.report_only and args.workdir is None:  # before a scratch directory is made, not to leave one behind
            raise MutationError("--report-only needs --workdir of an earlier run (a directory holding mutants/)")
        work = args.workdir or Path(tempfile.mkdtemp(prefix="flexlv-mutation-"))
        resume = args.workdir is not None and (work / "mutants").is_dir()
        if args.report_only and not resume:
            raise MutationError("--report-only needs --workdir of an earlier run (a directory holding mutants/)")
        if args.workdir is not None and not resume:
            if work.exists() and any(work.iterdir()):
                raise MutationError(f"--workdir {work} is neither empty nor an earlier run's directory")
            work.mkdir(parents=True, exist_ok=True)
        if not resume:
            prepare_copy(work, names)
        seconds = float("nan")
        if not args.report_only:
            # mutmut keeps its verdicts in mutants/: a second run in the same --workdir continues where it stopped
            print(f"mutating {', '.join(names)} in {work} (nice -n 19, {args.max_children} children"
                  f"{', resuming' if resume else ''})", flush=True)
            seconds = run_mutmut(work, args.max_children)
        status = statuses(work)
        equivalent = equivalents()
        # kills recorded by earlier rechecks count in every report, with or without --recheck
        recorded = recorded_kills(work)
        if args.recheck:
            wanted = {n.strip() for n in args.names.split(",") if n.strip()}
            unknown = sorted(wanted - set(status))
            if unknown:
                raise MutationError(f"--names: not mutants of this run: {', '.join(unknown)}")
            candidates = [m for m, st in sorted(status.items())
                          if (st in SURVIVED or st in NO_TESTS) and m not in equivalent and m not in recorded
                          and (not wanted or m in wanted)]
            tests = tests_of(names)
            print(f"rechecking {len(candidates)} survivors against {' '.join(tests)}", flush=True)
            recorded = recheck(work, candidates, tests, args.max_children, recorded)
        rechecked = {m: v for m, v in recorded.items() if status.get(m) in SURVIVED or status.get(m) in NO_TESTS}
        for mutant in rechecked:
            status[mutant] = "killed on recheck"
        survivors = []
        kept = [m for m, st in sorted(status.items()) if st not in KILLED and st not in NOT_CHECKED]
        diffs = diffs_of(work, kept)
        for mutant in kept:
            st = status[mutant]
            path = source_file(mutant)
            diff = diffs[mutant]
            survivors.append({"mutant": mutant, "module": module_of(path), "file": path,
                              "line": line_of(path, mutant, diff), "status": st,
                              "equivalent": equivalent.get(mutant), "diff": diff})
    except (MutationError, subprocess.CalledProcessError, OSError) as exc:
        print(f"mutation: error: {exc}", file=sys.stderr)
        return 2

    per_module = {}
    for mutant, st in status.items():
        mod = module_of(source_file(mutant))
        c = per_module.setdefault(mod, dict.fromkeys(COUNTS, 0))
        c["mutants"] += 1
        c["recheck_kills"] += st == "killed on recheck"
        c["killed" if st in KILLED else "survived" if st in SURVIVED else "timeout" if st in TIMEOUT
          else "no_tests" if st in NO_TESTS else "not_checked" if st in NOT_CHECKED else "other"] += 1
    total = {k: sum(c[k] for c in per_module.values()) for k in COUNTS}
    # a timeout is a detection (the mutant made a test hang), as in mutation-testing practice: listed, not a survivor
    timeouts = [s["mutant"] for s in survivors if s["status"] in TIMEOUT]
    survivors = [s for s in survivors if s["status"] not in TIMEOUT]
    unexplained = [s for s in survivors if not s["equivalent"]]
    report = {"modules": names, "seconds": None if math.isnan(seconds) else round(seconds, 1), "counts": per_module, "total": total,
              "n_unexplained": len(unexplained), "timeouts": timeouts,
              "killed_on_recheck": rechecked, "survivors": survivors}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=1) + "\n")
    if args.workdir is None:
        shutil.rmtree(work, ignore_errors=True)
    minutes = f"{seconds / 60:.1f} min" if not math.isnan(seconds) else "report only"

    # kill rate: (killed + timeout) over the mutants run to a verdict (an interrupted run leaves some not checked)
    print(f"{'module':18s}" + "".join(f"{k:>14s}" for k in COUNTS) + f"{'kill rate':>10s}")
    for mod, c in sorted(per_module.items()) + [("total", total)]:
        n_run = c["mutants"] - c["not_checked"]
        rate = 100.0 * (c["killed"] + c["timeout"]) / n_run if n_run else float("nan")
        print(f"{mod:18s}" + "".join(f"{c[k]:14d}" for k in COUNTS) + f"{rate:9.1f}%")
    print(f"{len(survivors) - len(unexplained)} survivors explained as equivalent, {len(unexplained)} unexplained; "
          f"{minutes}; report: {args.out}")
    for s in unexplained:
        print(f"  unexplained: {s['mutant']} ({s['file']}:{s['line']}, {s['status']})")
    if total["not_checked"]:
        print(f"{total['not_checked']} mutants not run to a verdict: run again with the same --workdir to continue")
    return 1 if unexplained or total["not_checked"] else 0


if __name__ == "__main__":
    sys.exit(main())
