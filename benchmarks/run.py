"""flexlv benchmarks: flexlv and the reference (python-control, scipy) timed side by side.

Run from the repository root after installing flexlv::

    python benchmarks/run.py            # everything (about a minute on 2 cores)
    python benchmarks/run.py --quick    # skips the 100x refined model
    python benchmarks/run.py --format json
    python benchmarks/run.py --accuracy # first elastic mode vs --refine: error, residual, estimate

Every case runs both codes on the same plant and inputs in the same process,
reports the best of ``--repeat`` runs for each, their ratio and the largest
relative difference of the results.  Memory of the refinement cases is the
peak resident set size of a fresh subprocess per case.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

import numpy as np


def best_time(fn, repeat: int):
    out, times = None, []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def rel_diff(a, b) -> float:
    a, b = np.asarray(a), np.asarray(b)
    scale = np.abs(b).max(axis=-1, keepdims=True)
    mask = scale > 1e-9 * np.abs(b).max()  # paths that are zero by decoupling are skipped
    return float((np.abs(a - b) / np.where(mask, scale, 1.0))[np.broadcast_to(mask, a.shape)].max())


def case_fem(repeat):
    import scipy.linalg as sla
    import flexlv

    def build():
        fem = flexlv.fem_model(flexlv.paper_vehicle())
        return fem.frequencies()

    t_flex, f = best_time(build, repeat)
    fem = flexlv.fem_model(flexlv.paper_vehicle())
    K, M = fem.K.toarray(), fem.M.toarray()
    t_ref, lam = best_time(lambda: sla.eigh(K, M, eigvals_only=True), repeat)
    f_ref = np.sqrt(np.maximum(lam, 0)) / (2 * np.pi)
    return dict(case="paper FEM: build + all modes (256 DoFs)", flexlv_s=t_flex,
                reference="scipy.linalg.eigh on the assembled dense M, K (solve only)", reference_s=t_ref,
                max_rel_diff=float(np.abs(f[3:] / f_ref[3:] - 1).max()))


def case_reductions(repeat):
    import flexlv
    v = flexlv.paper_vehicle()

    def all3():
        return [flexlv.reduce(v, m) for m in ("free-interface", "fixed-interface", "double-compatible")]

    t, models = best_time(all3, repeat)
    return dict(case="three reductions of the paper's vehicle (68, 80, 76 DoFs)", flexlv_s=t,
                reference=None, reference_s=None, max_rel_diff=None)


def flight_inputs(T):
    import flexlv
    from flexlv.response import thrust_inputs
    tr = flexlv.ascent(T, vehicle=flexlv.paper_vehicle())
    return thrust_inputs(flexlv.paper_vehicle(), tr.delta)


def case_time(method, repeat):
    import control
    import flexlv
    v = flexlv.paper_vehicle()
    FLIGHT_OUTPUTS = v.study_settings().flight_outputs
    model = flexlv.fem_model(v) if method == "fem" else flexlv.reduce(v, method)
    T = np.linspace(0.0, 160.0, 160001)
    U, names = flight_inputs(T)
    kw = dict(inputs=list(names), outputs=list(FLIGHT_OUTPUTS), damping=0.01, rigid_body=False)
    sys_ = flexlv.plant(model, **kw)
    t_ref, ref = best_time(lambda: control.forced_response(sys_, T, U), 1)
    t_flex, got = best_time(lambda: flexlv.modal_forced_response(model, T, U, **kw), repeat)
    return dict(case=f"160 s at 1 ms, 6 thrust inputs, {sys_.noutputs} outputs: {method} plant ({sys_.nstates} states)",
                flexlv_s=t_flex, reference="control.forced_response", reference_s=t_ref,
                max_rel_diff=rel_diff(got.outputs, ref.outputs))


def case_frf(method, repeat):
    import control
    import flexlv
    v = flexlv.paper_vehicle()
    FLIGHT_OUTPUTS = v.study_settings().flight_outputs
    model = flexlv.fem_model(v) if method == "fem" else flexlv.reduce(v, method)
    omega = 2 * np.pi * np.logspace(np.log10(0.5), np.log10(200.0), 2000)
    kw = dict(outputs=list(FLIGHT_OUTPUTS), damping=0.02, rigid_body=False)
    sys_ = flexlv.plant(model, **kw)
    t_ref, ref = best_time(lambda: control.frequency_response(sys_, omega), 1)
    t_flex, got = best_time(lambda: flexlv.modal_frequency_response(model, omega, **kw), repeat)
    H, H0 = np.asarray(got.complex), np.asarray(ref.complex)
    return dict(case=f"FRF at 2000 frequencies, 6 inputs x {sys_.noutputs} outputs: {method} plant ({sys_.nstates} states)",
                flexlv_s=t_flex, reference="control.frequency_response", reference_s=t_ref,
                max_rel_diff=rel_diff(H, H0))


REFINE_SCRIPT = r"""
import json, sys, time
import numpy as np
import flexlv
fac = int(sys.argv[1])
v = flexlv.paper_vehicle().refined(fac)
def peak_mb():
    # VmHWM: this process's peak resident set since exec (ru_maxrss would count the forked parent)
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return float("nan")
base = peak_mb()
t0 = time.perf_counter(); dc = flexlv.reduce(v, "double-compatible"); f = dc.frequencies(13)
t_red = time.perf_counter() - t0
rss_red = peak_mb()
t0 = time.perf_counter(); fem = flexlv.fem_model(v); f0 = fem.frequencies(13)
t_fem = time.perf_counter() - t0
print(json.dumps(dict(factor=fac, part_dofs=sum(p.n_dofs for p in v.parts), fem_dofs=fem.n_dofs,
      reduce_s=t_red, reduce_peak_mb=rss_red, import_peak_mb=base, fem_s=t_fem,
      first_flexible_hz=float(f[3]), fem_first_flexible_hz=float(f0[3]),
      max_rel_diff_first10=float(np.abs(f[3:] / f0[3:] - 1).max()))))
"""


ACCURACY_SCRIPT = r"""
import json, sys, time
import numpy as np
import flexlv
from flexlv import eigen
from flexlv.limits import mesh_estimate
v0 = flexlv.paper_vehicle()
fac = int(sys.argv[1])
f = [flexlv.fem_model(v0.refined(k)).frequencies(4)[3] for k in (1, 2)]
ref = f[1] + (f[1] - f[0]) / 15  # Richardson (h^4) from two meshes far from round-off
v = v0.refined(fac)
est = mesh_estimate(v, 13)
t0 = time.perf_counter()
fem = flexlv.fem_model(v)
K, M = fem.K, fem.M
if fem.n_dofs <= eigen.DENSE_LIMIT:
    lam, vec = eigen.dense_modes(K, M)
    lam, vec = lam[:14], vec[:, :14]
else:
    lam, vec = eigen.sparse_lowest_modes(K, M, 13, 1)
lam, vec, nr = eigen.split_rigid(lam, vec, M, fem.rigid_body_modes(), 1e-12 * eigen.omega2_scale(K, M))
eta = eigen.relative_residuals(K, M, lam[:13], vec[:, :13], nr)
f1 = float(np.sqrt(lam[3]) / (2 * np.pi))
try:
    flexlv.limits.check_mesh(v)
    accepted = True
except flexlv.FlexlvError:
    accepted = False
print(json.dumps(dict(factor=fac, fem_dofs=fem.n_dofs, f1_hz=f1, converged_hz=float(ref), rel_error=f1 / ref - 1,
                      eta=float(eta[3]), predicted_eta=est.predicted_residual, check_mesh_accepts=accepted,
                      solve_s=time.perf_counter() - t0)))
"""


def case_accuracy(factors):
    rows = []
    for fac in factors:
        r = subprocess.run([sys.executable, "-c", ACCURACY_SCRIPT, str(fac)], capture_output=True, text=True,
                           check=True)
        rows.append(json.loads(r.stdout))
    return rows


def case_refinement(factors):
    rows = []
    for fac in factors:
        r = subprocess.run([sys.executable, "-c", REFINE_SCRIPT, str(fac)], capture_output=True, text=True, check=True)
        rows.append(json.loads(r.stdout))
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="skip the 100x refined model")
    p.add_argument("--repeat", type=int, default=3, help="runs of each flexlv case (best kept; default 3)")
    p.add_argument("--format", choices=("table", "json"), default="table")
    p.add_argument("--accuracy", action="store_true",
                   help="only the accuracy table of the first elastic mode under --refine (1x to 500x)")
    args = p.parse_args(argv)
    if args.accuracy:
        acc = case_accuracy((1, 10, 30, 100, 120, 150, 200, 300, 500))
        if args.format == "json":
            print(json.dumps(acc, indent=2))
            return 0
        from flexlv.tables import format_table
        print(format_table(["refine", "FEM DoFs", "f1 (Hz)", "converged (Hz)", "rel. error", "residual eta",
                            "predicted eta", "check_mesh", "solve (s)"],
                           [[r["factor"], r["fem_dofs"], f"{r['f1_hz']:.9f}", f"{r['converged_hz']:.9f}", r["rel_error"], r["eta"],
                             r["predicted_eta"], "accepts" if r["check_mesh_accepts"] else "refuses", r["solve_s"]]
                            for r in acc], digits=3))
        print("\nThe modes are computed unchecked here (so that refused levels show their numbers too); "
              "flexlv itself refuses eta > 1e-4 (flexlv.eigen.EIGENVALUE_RTOL).")
        return 0
    cases = []
    steps = [("FEM", lambda: case_fem(args.repeat)), ("reductions", lambda: case_reductions(args.repeat)),
             ("time response, FEM", lambda: case_time("fem", args.repeat)),
             ("time response, double-compatible", lambda: case_time("double-compatible", args.repeat)),
             ("FRF, FEM", lambda: case_frf("fem", args.repeat)),
             ("FRF, double-compatible", lambda: case_frf("double-compatible", args.repeat))]
    for name, fn in steps:
        print(f"... {name}", file=sys.stderr, flush=True)
        cases.append(fn())
    factors = (1, 10) if args.quick else (1, 10, 100)
    print(f"... refinement {factors}", file=sys.stderr, flush=True)
    refine = case_refinement(factors)
    if args.format == "json":
        print(json.dumps({"cases": cases, "refinement": refine}, indent=2))
        return 0
    from flexlv.tables import format_table
    rows = []
    for c in cases:
        ratio = c["reference_s"] / c["flexlv_s"] if c["reference_s"] else float("nan")
        rows.append([c["case"], c["flexlv_s"], c["reference"] or "-",
                     c["reference_s"] if c["reference_s"] is not None else float("nan"), ratio,
                     c["max_rel_diff"] if c["max_rel_diff"] is not None else float("nan")])
    print(format_table(["case", "flexlv (s)", "reference", "reference (s)", "speed-up", "max rel. diff"], rows, digits=3))
    print()
    print("Double-compatible reduction of the refined vehicle (retained modes 56/10/10 at every factor):")
    rr = [[r["factor"], r["part_dofs"], r["fem_dofs"], r["reduce_s"], r["reduce_peak_mb"], r["import_peak_mb"],
           r["fem_s"], r["first_flexible_hz"], r["fem_first_flexible_hz"], r["max_rel_diff_first10"]] for r in refine]
    print(format_table(["refinement", "part DoFs", "FEM DoFs", "reduce (s)", "peak RSS (MB)", "of which imports (MB)",
                        "FEM modes (s)", "DC f1 (Hz)", "FEM f1 (Hz)", "max rel diff, 10 modes"], rr, digits=7))
    t = {r["factor"]: r["reduce_s"] for r in refine}
    print("reduction time growth: " + ", ".join(f"{k}x: {v:.3f} s" for k, v in t.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
