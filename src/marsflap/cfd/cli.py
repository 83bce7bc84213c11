"""``marsflap ns ...``: the shell commands of the Navier-Stokes verification.

``marsflap ns run CASE_DIR`` meshes and solves a written case (or reads back a finished one) and
prints its results; the OpenMDAO component runs exactly this command.  ``marsflap ns write``
writes a case from a dimensional design; ``marsflap ns show`` prints a finished case's results.
The lead's CLI (``marsflap.cli``) calls :func:`add_ns_parser`; ``python -m marsflap.cfd`` runs
the same commands without it.
"""

import argparse
import math
import signal
import sys


#: the ``ns --help`` text (plain text: argparse prints it as it stands)
DESCRIPTION = ("Navier-Stokes verification with OpenFOAM: write a case for a sized design, run it "
               "(mesh and solve), show the results of a finished case.")


def add_ns_parser(subparsers):
    """Add the ``ns`` command (with run/write/show) to an argparse ``subparsers`` object."""
    ns = subparsers.add_parser("ns", help="Navier-Stokes verification with OpenFOAM",
                               description=DESCRIPTION)
    sub = ns.add_subparsers(dest="ns_command", required=True)
    _fill_subcommands(sub)
    ns.set_defaults(func=handle_ns)
    return ns


def _fill_subcommands(sub):
    from marsflap.cfd.settings import RunSettings

    defaults = RunSettings()     # one source for the defaults (docs/openfoam.md states them)
    run = sub.add_parser("run", help="mesh and solve a written case (a finished case is read back)")
    run.add_argument("case_dir")
    run.add_argument("--n-procs", type=int, default=None,
                     help="MPI ranks (default: as written in the case)")
    run.add_argument("--wall-time-limit", type=float, default=3600.0,
                     help="seconds, positive and finite (default 3600)")
    run.add_argument("--force", action="store_true", help="rerun even if finished")
    run.add_argument("--quiet", action="store_true",
                     help="no progress lines on stderr (tool, periods simulated, ETA)")

    write = sub.add_parser("write", help="write a case for a dimensional design (SI units)")
    write.add_argument("case_dir")
    for name, hlp in (("c", "mean chord (m)"), ("R", "span of one wing (m)"),
                      ("f", "flapping frequency (Hz)"), ("Phi", "flapping amplitude (deg)"),
                      ("rho", "density (kg/m^3)"), ("mu", "dynamic viscosity (Pa s)"),
                      ("U-ref", "reference speed (m/s)")):
        write.add_argument(f"--{name}", type=float, required=True, help=hlp)
    write.add_argument("--mass", type=float, default=float("nan"), help="vehicle mass (kg)")
    write.add_argument("--g", type=float, default=float("nan"), help="gravity (m/s^2)")
    write.add_argument("--pitch-amplitude", type=float, default=45.0, help="A (deg), default 45")
    write.add_argument("--level", default=defaults.level,
                       help=f"mesh resolution level (default {defaults.level})")
    write.add_argument("--n-periods", type=int, default=defaults.n_periods,
                       help=f"flapping periods simulated (default {defaults.n_periods})")
    write.add_argument("--max-courant", type=float, default=defaults.max_courant)
    write.add_argument("--steps-per-period", type=int, default=None)
    write.add_argument("--extend-to", type=int, default=None,
                       help="extend the run up to this many periods until <CL> converges")
    write.add_argument("--cycle-tolerance", type=float, default=defaults.cycle_tolerance)
    write.add_argument("--n-procs", type=int, default=1)
    write.add_argument("--overwrite", action="store_true")

    show = sub.add_parser("show", help="print the results of a finished case (hashes checked)")
    show.add_argument("case_dir")


def handle_ns(args, prog="marsflap ns"):
    """Run one ``ns`` subcommand; return the process exit code (0 ok, 1 failed, 2 bad input).  Errors
    are one line on stderr, ``<prog>: error: ...`` (``marsflap COMMAND: error:`` as every marsflap
    command)."""
    from marsflap.cfd.case import read_case_meta, write_case
    from marsflap.cfd.json_files import json_text
    from marsflap.cfd.settings import RunSettings
    from marsflap.cfd.design import design_from_sizing
    from marsflap.cfd.locks import CaseBusyError
    from marsflap.cfd.integrity import check_results
    from marsflap.cfd.openfoam_env import OpenFOAMNotFoundError
    from marsflap.cfd.runner import case_state, run_case
    from marsflap.cfd.status import CaseFailedError, CaseInterruptedError

    try:
        if args.ns_command == "run":
            res = run_case(args.case_dir, n_procs=args.n_procs,
                           wall_time_limit=args.wall_time_limit, force=args.force,
                           progress=not args.quiet or None)
        elif args.ns_command == "write":
            d = design_from_sizing(args.c, args.R, args.f, math.radians(args.Phi), args.rho,
                                   args.mu, args.U_ref, args.mass, args.g,
                                   A=math.radians(args.pitch_amplitude))
            st = RunSettings(level=args.level, n_periods=args.n_periods,
                             max_courant=args.max_courant, steps_per_period=args.steps_per_period,
                             extend_to=args.extend_to, cycle_tolerance=args.cycle_tolerance)
            meta = write_case(d, args.case_dir, st, n_procs=args.n_procs, overwrite=args.overwrite)
            print(f"wrote case {args.case_dir} (identity {meta['identity']}, level {args.level}, "
                  f"Re {d.Re:.1f}, AR {d.aspect_ratio:.2f})")
            return 0
        else:
            read_case_meta(args.case_dir)   # a directory that is not a case: say so (exit 2)
            state, res, why = check_results(args.case_dir)
            if res is None:
                _, msg = case_state(args.case_dir)
                print(f"{prog}: error: {args.case_dir} holds no finished results ({msg})",
                      file=sys.stderr)
                return 1
            if state != "verified":
                print(f"{prog}: {'warning' if state == 'unverified-legacy' else 'note'}: {why}",
                      file=sys.stderr)
    except CaseInterruptedError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 128 + int(exc.signum or 2)
    except CaseBusyError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 1
    except (ValueError, FileNotFoundError, FileExistsError) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except OpenFOAMNotFoundError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 3
    except CaseFailedError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 1
    keys = ("CL_mean", "L_mean", "lift_to_weight", "cycle_change_CL", "n_periods", "CP_aero_flap",
            "CP_aero_pitch", "CP_aero", "cells", "steps_per_period", "wall_s", "results_check")
    print(json_text({k: res.get(k) for k in keys}))
    return 0


def main(argv=None):
    # a SIGTERM (e.g. ExternalCodeComp's timeout) unwinds through the runner, which then stops
    # the OpenFOAM tool it started instead of leaving it running
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    ap = argparse.ArgumentParser(prog="python -m marsflap.cfd", description=DESCRIPTION)
    sub = ap.add_subparsers(dest="ns_command", required=True)
    _fill_subcommands(sub)
    return handle_ns(ap.parse_args(argv), prog="python -m marsflap.cfd")
