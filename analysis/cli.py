"""The ``analyze`` command: FRFs from traces, interaction (RGA) and loop margins.

    analyze measure SCRIPT.ops --each VAR=V1,V2,... [--duration S] [--seed N]
            [--set Comp.prop=VALUE ...] [--out DIR] [--scheduler ADDRESS|local] [--workers N]
    analyze frf TRACE.csv [TRACE2.csv ...] --d COLS --u COLS --e COLS [--fs HZ]
            [--resolution HZ] [--start S] [--end S] [--json OUT.json] [--plot OUT.png]
    analyze rga --frf FRF.json [--script SCRIPT.ops --output-transform NAME
            --input-transform NAME] [--json OUT.json] [--plot OUT.png]
    analyze margins --frf FRF.json --script SCRIPT.ops --controller NAME
            [--output-transform NAME --input-transform NAME] [--differentiate]
            [--json OUT.json] [--plot OUT.png]

Bad input (files, columns, scripts, sizes) ends with a one-line message and status 2.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from deployer.batch import BatchOptions

from .command import run_guarded, write_json
from .errors import AnalysisError

EPILOG = """examples (SERGIO's base, docs/analysis.md):
  FRF_WHEEL=1 deployer sergio/frf_base_air.ops --duration 30
  analyze measure sergio/frf_base_floor.ops --each FRF_WHEEL=1,2,3,4 --duration 30
  analyze frf frf_base_air_wheel1.csv --d 'Noise.out[0]' --u 'PlantInput.out[0]' \\
      --e 'Controller.jointErrors[0]' --start 1 --two-mass --plot air1.png
  analyze frf frf_base_floor_wheel{1,2,3,4}.csv --d Noise.out --u PlantInput.out \\
      --e Controller.jointErrors --start 1 --json floor.json --plot floor.png
  analyze rga --frf floor.json --script sergio/base.ops \\
      --output-transform WheelsToRobot --input-transform RobotToWheels --plot rga.png
  analyze margins --frf floor.json --script sergio/base.ops --controller Controller \\
      --output-transform WheelsToRobot --input-transform RobotToWheels --differentiate \\
      --names x,y,phi --plot base.png
"""


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text!r} must be a positive number")
    return value


def _nonnegative(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"{text!r} must be a number >= 0")
    return value


def build_parser() -> argparse.ArgumentParser:
    """The command line."""
    p = argparse.ArgumentParser(prog="analyze", description=__doc__.split("\n\n")[0], epilog=EPILOG,
                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--debug", action="store_true", help="show Python tracebacks of failures")
    sub = p.add_subparsers(dest="command", metavar="{measure,frf,rga,margins}")
    sub.required = True

    me = sub.add_parser("measure", help="run a measurement script once per value of a variable, as a batch",
                        description="Run SCRIPT with the deployer once per value of an environment "
                        "variable (the runs of a MIMO FRF: one per excited input), as a batch: on a local "
                        "process pool, or on a Dask cluster (docs/batch.md). Each run works in a "
                        "temporary directory; the files it writes there (the traces) are written to --out.")
    me.add_argument("script", metavar="SCRIPT.ops", help="the measurement script")
    me.add_argument("--each", required=True, metavar="VAR=V1,V2,...",
                    help="the environment variable and its value in each run, e.g. FRF_WHEEL=1,2,3,4")
    me.add_argument("--duration", type=_positive, metavar="S", help="simulated seconds of each run "
                    "(default: until the script ends)")
    me.add_argument("--seed", type=int, default=0, help="deployer --seed of every run (default 0)")
    me.add_argument("--set", action="append", default=[], metavar="Comp.prop=VALUE",
                    help="override a property in every run, as deployer --set")
    me.add_argument("--out", default=".", metavar="DIR", help="where the runs' files go (default: here)")
    BatchOptions.add_arguments(me)

    f = sub.add_parser("frf", help="FRF by the three-point method from traces",
                       description="Sensitivity S (d -> u), process sensitivity PS (d -> e) and the "
                       "plant P = -PS S^-1 with coherence, Welch-averaged (thesis 2.3.1). One trace "
                       "per excited input, in the order of the --d columns.")
    f.add_argument("traces", nargs="+", metavar="TRACE.csv", help="CSV traces with a header")
    f.add_argument("--d", required=True, metavar="COLS",
                   help="disturbance columns, one per trace (a port name means all its elements)")
    f.add_argument("--u", required=True, metavar="COLS", help="plant input columns (d included)")
    f.add_argument("--e", required=True, metavar="COLS", help="error columns e = r - y")
    f.add_argument("--fs", type=_positive, metavar="HZ", help="sampling rate (default: from the time column)")
    f.add_argument("--resolution", type=_positive, metavar="HZ",
                   help="frequency resolution (default: the finest with at least 8 averages)")
    f.add_argument("--start", type=_nonnegative, default=0.0, metavar="S",
                   help="skip the first S seconds of every trace (transients)")
    f.add_argument("--end", type=_positive, metavar="S", help="use the traces up to S seconds")
    f.add_argument("--two-mass", action="store_true",
                   help="fit a two-mass drive-train model to each diagonal element (compliance)")
    f.add_argument("--json", metavar="OUT.json", help="write f, P, S, PS and coherence")
    f.add_argument("--plot", metavar="OUT.png", help="Bode plot with coherence (needs matplotlib)")
    f.add_argument("--title", default="", help="title of the figures")
    f.add_argument("--unit", default="", help="unit of P for the axis label, e.g. rad/Nm")

    r = sub.add_parser("rga", help="RGA and RGA number over frequency (eqs. 2.12-2.14)",
                       description="RGA number of the FRF's plant and, with transformations from a "
                       "script's MATH::MatrixTransform components, of the transformed plant "
                       "(robot space: T_Rw^+ P T_tau,Rw).")
    r.add_argument("--frf", required=True, metavar="FRF.json", help="an FRF written by analyze frf --json")
    _add_script_options(r, controller=False)
    r.add_argument("--fmin", type=_positive, metavar="HZ", help="lowest frequency used")
    r.add_argument("--fmax", type=_positive, metavar="HZ", help="highest frequency used")
    r.add_argument("--at", metavar="HZ,HZ,...", help="frequencies of the table (default: log-spaced)")
    r.add_argument("--json", metavar="OUT.json", help="write the RGA and RGA numbers")
    r.add_argument("--plot", metavar="OUT.png", help="RGA numbers over frequency (needs matplotlib)")
    r.add_argument("--title", default="", help="title of the figure")

    m = sub.add_parser("margins", help="open loops, bandwidth, phase and modulus margins, MIMO criterion",
                       description="Open loop L_i = P_ii C_i per direction with the FILTERS::Controller "
                       "of a script, as the script configures it (thesis table 2.1), and the "
                       "decentralised MIMO criterion sigma_max(T~) < 1/mu(E_T) (eqs. 2.17-2.19).")
    m.add_argument("--frf", required=True, metavar="FRF.json", help="an FRF written by analyze frf --json")
    _add_script_options(m, controller=True)
    m.add_argument("--differentiate", action="store_true",
                   help="the loop feeds back velocities: finite differences (1 - z^-1)/Ts of the "
                   "FRF's outputs (SOEM::ReadEncoders.vel)")
    m.add_argument("--elements", metavar="I,J,...",
                   help="controller elements (1-based) for the FRF's directions (default: all)")
    m.add_argument("--names", metavar="A,B,...", help="names of the directions (e.g. x,y,phi)")
    m.add_argument("--fmin", type=_positive, metavar="HZ",
                   help="lowest frequency used (keep an incoherent low end out)")
    m.add_argument("--fmax", type=_positive, metavar="HZ", help="highest frequency used")
    m.add_argument("--json", metavar="OUT.json", help="write the open loops, margins and MIMO check")
    m.add_argument("--plot", metavar="OUT.png",
                   help="open-loop Bode; also OUT_nyquist.png and (MIMO) OUT_mimo.png")
    m.add_argument("--title", default="", help="title of the figures")
    return p


def _add_script_options(p: argparse.ArgumentParser, controller: bool) -> None:
    p.add_argument("--script", required=controller, metavar="SCRIPT.ops",
                   help="deployment script configuring the components (not run)")
    if controller:
        p.add_argument("--controller", required=True, metavar="NAME",
                       help="the FILTERS::Controller component")
    p.add_argument("--output-transform", metavar="NAME",
                   help="MATH::MatrixTransform applied to the FRF's outputs (e.g. WheelsToRobot)")
    p.add_argument("--input-transform", metavar="NAME",
                   help="MATH::MatrixTransform feeding the FRF's inputs (e.g. RobotToWheels)")
    p.add_argument("--set", action="append", default=[], metavar="Comp.prop=VALUE",
                   help="override a property of the script, as deployer --set")


# -- measure -------------------------------------------------------------------------------
def cmd_measure(args: argparse.Namespace) -> int:
    from .measure import measure, parse_each
    variable, values = parse_each(args.each)
    for run, paths, wall in measure(args.script, variable, values, args.duration, Path(args.out), args.seed,
                                    tuple(args.set), BatchOptions.from_args(args)):
        names = ", ".join(str(p) for p in paths) or "no files"
        print(f"{run}: {names} ({wall:.0f} s wall)")
    return 0


# -- frf -----------------------------------------------------------------------------------
def _read_runs(args: argparse.Namespace):
    from .frf import spectral_setup, three_point
    from .traces import read_trace, sample_rate, select, signals, window

    traces = [read_trace(t) for t in args.traces]
    d_cols = select(traces[0], args.d, "--d")
    if len(d_cols) != len(traces):
        if len(traces) == 1:
            raise AnalysisError(f"--d names {len(d_cols)} columns ({', '.join(d_cols)}) but one trace "
                                f"is given: give one trace per excited input, in the order of --d")
        raise AnalysisError(f"--d names {len(d_cols)} column(s) ({', '.join(d_cols)}) for "
                            f"{len(traces)} traces: give one trace per excited input")
    fs_all = [sample_rate(t, args.fs) for t in traces]
    fs = fs_all[0]
    for t, f in zip(traces, fs_all):
        if abs(f - fs) > 1e-6 * fs:
            raise AnalysisError(f"{t.path} is sampled at {f:g} Hz, {traces[0].path} at {fs:g} Hz")
    runs, u_cols, e_cols = [], None, None
    for j, t in enumerate(traces):
        t = window(t, fs, args.start, args.end)
        d_here = select(t, args.d, "--d")
        u_here = select(t, args.u, "--u")
        e_here = select(t, args.e, "--e")
        if u_cols is None:
            u_cols, e_cols = u_here, e_here
        elif u_here != u_cols or e_here != e_cols:
            raise AnalysisError(f"{t.path}: --u/--e select other columns than in {traces[0].path}")
        x = signals(t, [d_here[j], *u_here, *e_here])
        nu = len(u_here)
        runs.append((x[0], x[1:1 + nu], x[1 + nu:]))
    sp = spectral_setup(min(r[0].size for r in runs), fs, args.resolution)
    return three_point(runs, sp, d_cols, u_cols, e_cols, [str(t) for t in args.traces])


def cmd_frf(args: argparse.Namespace) -> int:
    from . import report
    frf = _read_runs(args)
    print(report.frf_summary(frf))
    fits = []
    if args.two_mass:
        from .identify import fit_two_mass
        ts = 1.0 / frf.spectral.fs
        print("\nTwo-mass drive-train fit per diagonal element (coherence > 0.8, weighted):")
        for i in range(min(frf.shape)):
            coh = np.minimum(frf.coherence[i, i], frf.coherence_S[i, i])
            fit = fit_two_mass(frf.f, frf.P[i, i], ts, np.where(coh > 0.8, coh, 0.0))
            fits.append(fit)
            print(f"  P[{i + 1},{i + 1}]: anti-resonance {fit.antiresonance:.3g} Hz, resonance "
                  f"{fit.resonance:.3g} Hz; J_a {fit.j_a:.3g}, J_b {fit.j_b:.3g}, k {fit.k:.4g}, "
                  f"c {fit.c:.3g} (units of P), delay {fit.delay} samples, rms error {fit.rms_error_db:.2f} dB")
    if args.json:
        data = frf.to_json()
        if fits:
            data["two_mass"] = [dict(fit.__dict__, antiresonance=fit.antiresonance,
                                     resonance=fit.resonance) for fit in fits]
        _write_json(args.json, data)
        print(f"\nwrote {args.json}")
    if args.plot:
        from . import plots
        n, m = frf.shape
        title = args.title or (f"Plant FRF, three-point method ({frf.spectral.resolution:.3g} Hz resolution)")
        diag = [(f"P{i + 1}{i + 1}" if n > 1 else "P", frf.P[i, i]) for i in range(min(n, m))]
        coh = []
        for i in range(min(n, m)):
            tag = f"{i + 1}{i + 1}" if n > 1 else ""
            coh += [(f"PS{tag} (d->e)", frf.coherence[i, i]), (f"S{tag} (d->u)", frf.coherence_S[i, i])]
        written = [plots.bode(frf.f, diag, args.plot, title, args.unit, coh)]
        prefix = args.title + ": " if args.title else ""
        tags = ["" if n == 1 else f"{i + 1}{i + 1}" for i in range(min(n, m))]
        sens = [(f"S{t}", frf.S[i, i]) for i, t in enumerate(tags)] + \
            [(f"PS{t}", frf.PS[i, i]) for i, t in enumerate(tags)]
        written.append(plots.bode(frf.f, sens, plots.sibling(args.plot, "sensitivities"),
                                  prefix + "sensitivity S and process sensitivity PS", "", coh))
        if n > 1 or m > 1:
            written.append(plots.magnitude_matrix(frf.f, frf.P, plots.sibling(args.plot, "matrix"),
                                                  prefix + "plant FRF, every element", args.unit))
        print("wrote " + ", ".join(written))
    return 0


def _write_json(path: str, data: dict[str, Any]) -> None:
    write_json(path, data)


# -- transformations from a script --------------------------------------------------------------
def _transforms(args: argparse.Namespace, components: dict | None):
    from .script import find, matrix
    if components is None:
        if args.output_transform or args.input_transform:
            raise AnalysisError("--output-transform/--input-transform name components of a script: "
                                "give it with --script")
        return None, None, ""
    left = right = None
    parts = []
    if args.output_transform:
        left = matrix(find(components, args.output_transform, "MATH::MatrixTransform"))
        parts.append(args.output_transform)
    parts.append("P")
    if args.input_transform:
        right = matrix(find(components, args.input_transform, "MATH::MatrixTransform"))
        parts.append(args.input_transform)
    return left, right, " . ".join(parts)


def _csv_floats(text: str | None, what: str) -> list[float] | None:
    if not text:
        return None
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise AnalysisError(f"{what}: expected comma-separated numbers, got {text!r}") from None


# -- rga -------------------------------------------------------------------------------------
def cmd_rga(args: argparse.Namespace) -> int:
    from . import report
    from .frf import FRF
    from .rga import rga, rga_number, transform
    from .script import deploy

    frf = FRF.load(args.frf).band(args.fmin, args.fmax)
    n, m = frf.shape
    if n != m:
        raise AnalysisError(f"{args.frf}: the plant is {n} x {m}; the RGA needs a square plant")
    components = deploy(args.script, args.set) if args.script else None
    left, right, how = _transforms(args, components)
    curves = [(f"{n} x {n} (as measured)", rga_number(frf.P))]
    lam_t = None
    if left is not None or right is not None:
        pt = transform(frf.P, left, right)
        if pt.shape[0] != pt.shape[1]:
            raise AnalysisError(f"the transformed plant {how} is {pt.shape[0]} x {pt.shape[1]}: not square")
        curves.append((f"{pt.shape[0]} x {pt.shape[0]} ({how})", rga_number(pt)))
        lam_t = rga(pt)
    print(f"RGA number sum|RGA(P) - I| (thesis eqs. 2.12-2.14) of {args.frf}")
    print(report.rga_table(frf.f, curves, _csv_floats(args.at, "--at")))
    for label, r in curves:
        low = np.isfinite(r) & (r < 0.1)
        print(f"  RGA number below 0.1, {label}: {report.ranges_text(frf.f, low)}")
    if args.json:
        lam = rga(frf.P)
        out: dict[str, Any] = {"f": frf.f.tolist(), "rga_number": curves[0][1].tolist(),
                               "rga": np.stack([lam.real, lam.imag], -1).tolist()}
        if lam_t is not None:
            out["rga_number_transformed"] = curves[1][1].tolist()
            out["rga_transformed"] = np.stack([lam_t.real, lam_t.imag], -1).tolist()
            out["transformation"] = how
        _write_json(args.json, out)
        print(f"wrote {args.json}")
    if args.plot:
        from . import plots
        title = args.title or "RGA number over frequency"
        print("wrote " + plots.rga_numbers(frf.f, curves, args.plot, title, frf.min_coherence()))
    return 0


# -- margins ---------------------------------------------------------------------------------
def _indices(text: str | None, size: int, what: str) -> list[int] | None:
    if not text:
        return None
    try:
        idx = [int(x) - 1 for x in text.split(",") if x.strip()]
    except ValueError:
        raise AnalysisError(f"{what}: expected comma-separated 1-based indices, got {text!r}") from None
    bad = [i + 1 for i in idx if not 0 <= i < size]
    if bad:
        raise AnalysisError(f"{what}: {bad} outside 1..{size}")
    return idx


def cmd_margins(args: argparse.Namespace) -> int:
    from . import report
    from .frf import FRF
    from .loops import differentiator, mimo_check, siso_margins
    from .rga import transform
    from .script import controller_model, deploy, find, neighbours

    frf = FRF.load(args.frf)
    fmax = args.fmax
    if frf.spectral is not None:
        # the Welch estimate at Nyquist is real by construction (and a Tustin low-pass has
        # its zero there): no phase to judge a margin by
        below = 0.5 * frf.spectral.fs - 0.5 * frf.spectral.resolution
        fmax = below if fmax is None else min(fmax, below)
    frf = frf.band(args.fmin, fmax)
    components = deploy(args.script, args.set)
    ctrl = controller_model(find(components, args.controller, "FILTERS::Controller"))
    left, right, how = _transforms(args, components)
    p = transform(frf.P, left, right)
    n, m = p.shape[:2]
    if n != m:
        raise AnalysisError(f"the plant {how or 'P'} is {n} x {m}: the loops need as many outputs as "
                            f"inputs (transformations? {neighbours(components, args.controller)})")
    elements = _indices(args.elements, ctrl.size, "--elements")
    if elements is None:
        if n != ctrl.size:
            hint = neighbours(components, args.controller)
            raise AnalysisError(f"the plant {how or 'P'} has {n} directions, {args.controller} controls "
                                f"{ctrl.size}: choose them with --elements"
                                + (f", or transform the plant: {hint}" if hint else ""))
        elements = list(range(n))
    if len(elements) != n:
        raise AnalysisError(f"--elements names {len(elements)} controller elements for a {n} x {n} plant")
    fs = frf.spectral.fs if frf.spectral else None
    if fs and abs(fs * ctrl.sampling_time - 1.0) > 1e-6:
        print(f"note: the FRF is sampled at {fs:g} Hz, {args.controller} at {1 / ctrl.sampling_time:g} Hz")
    if args.differentiate:
        ts = 1.0 / fs if fs else ctrl.sampling_time
        p = p * differentiator(frf.f, ts)[None, None, :]
    c = ctrl.response(frf.f, elements)
    names = [s.strip() for s in args.names.split(",")] if args.names else [str(e + 1) for e in elements]
    if len(names) != n:
        raise AnalysisError(f"--names gives {len(names)} names for {n} directions")
    loops = [p[i, i] * c[i] for i in range(n)]
    margins = [siso_margins(frf.f, loop) for loop in loops]
    space = f" in the space {how}" if how else ""
    print(f"Loops of {args.controller} (FILTERS::Controller, Ts = {ctrl.sampling_time * 1e3:g} ms) "
          f"with {args.frf}{space}{', velocity by finite difference' if args.differentiate else ''}; "
          f"band {frf.f[0]:.3g}-{frf.f[-1]:.3g} Hz")
    print(report.margins_table(names, ctrl.settings, elements, margins))
    check = None
    if n > 1:
        check = mimo_check(frf.f, p, c)
        print()
        print(report.mimo_text(check))
    if args.json:
        out: dict[str, Any] = {"f": frf.f.tolist(), "directions": names,
                               "margins": {nm: mg.as_dict() for nm, mg in zip(names, margins)},
                               "open_loop": [np.stack([lp.real, lp.imag], -1).tolist() for lp in loops]}
        if check is not None:
            out["mimo"] = {"sigma_T": check.sigma_t.tolist(), "mu_lower": check.mu_lower.tolist(),
                           "mu_upper": check.mu_upper.tolist(), "worst": check.worst()[0],
                           "worst_at": check.worst()[1], "satisfied": check.satisfied()}
        _write_json(args.json, out)
        print(f"wrote {args.json}")
    if args.plot:
        from . import plots
        base = args.title or f"{args.controller}"
        coh = frf.min_coherence()
        coh_curves = [("lowest coherence of the measured FRF's diagonal (S, PS)", coh)] \
            if np.isfinite(coh).any() else []
        written = [plots.bode(frf.f, [(f"L {nm}", lp) for nm, lp in zip(names, loops)], args.plot,
                              f"{base}: open loop L = P C", "", coh_curves)]
        written.append(plots.nyquist([(f"L {nm}", lp) for nm, lp in zip(names, loops)],
                                     plots.sibling(args.plot, "nyquist"), f"{base}: Nyquist of the open loops"))
        if check is not None:
            written.append(plots.mimo_criterion(frf.f, check.sigma_t, check.mu_upper,
                                                plots.sibling(args.plot, "mimo"),
                                                f"{base}: MIMO stability, decentralised control (eq. 2.17)"))
        print("wrote " + ", ".join(written))
    return 0


COMMANDS = {"measure": cmd_measure, "frf": cmd_frf, "rga": cmd_rga, "margins": cmd_margins}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``analyze``; returns the exit status (2 for bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    return run_guarded(lambda: COMMANDS[args.command](args), f"analyze {args.command}", args.debug)


if __name__ == "__main__":
    sys.exit(main())
