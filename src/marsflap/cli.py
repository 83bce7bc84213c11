"""The ``marsflap`` command line.

    marsflap size [--mass 10g] [--aspect-ratio 4] [--reduced-frequency 0.2] [--json]
    marsflap train --dataset DATA.csv --out DIR        # retrain networks from any data set
    marsflap dataset quasi-steady --out DIR            # generate the quasi-steady training set
    marsflap ns run CASE_DIR                           # Navier-Stokes verification (OpenFOAM)
    marsflap n2 --out n2.html                          # N2 diagram of the vehicle model
    marsflap mission --payload 5g --flight-time 10min [--optimise] [--json]   # size for a mission

With no arguments, ``marsflap size`` sizes the paper's showcase vehicle (10 g, AR 4, k 0.2).

Here: the parser, ``main`` and its one-line errors, ``train`` and ``dataset``; the commands ``size``,
``mission`` and ``optimise`` are :mod:`marsflap.cli_size`, :mod:`marsflap.cli_mission` and
:mod:`marsflap.cli_optimise`, the values the options accept :mod:`marsflap.cli_arguments`.
"""

import argparse
import os
import re
import sys

from .cli_arguments import (LIFT_MARGIN_HELP, _fraction, _mach, _positive, parse_angle, parse_frequency,
                            parse_length, parse_lift_margin, parse_mass, parse_time)
from .cli_mission import _mission
from .cli_optimise import _optimise
from .cli_size import _size


def _train(args):
    from .surrogate.build import train_model
    from .surrogate.dataset import Dataset
    ds = Dataset.load(args.dataset)
    if not ds.split:
        ds.make_split(args.n_test, args.seed)
    outputs = args.outputs.split(",") if args.outputs else None
    metrics = train_model(ds, args.out, outputs=outputs, n_members=args.members, seed=args.seed,
                          adam_steps=args.adam_steps)
    for o, m in metrics.items():
        e = m["test_eq7"]
        print(f"{o}: held-out eq. 7 error max {e['max_percent']:.3g} %, min {e['min_percent']:.3g} %, "
              f"mean {e['mean_percent']:.3g} % over {e['n_cases']} cases")
    print(f"wrote {args.out} (use it with surrogate='{args.out}')")
    return 0


def _dataset(args):
    from .surrogate import quasi_steady_source
    ds = quasi_steady_source.generate(levels=args.levels)
    path = ds.save(args.out)
    print(f"wrote {ds.n_cases} cases ({ds.source['label']}) to {path}")
    return 0


#: set to 1 (or pass ``--debug``) to get the full traceback of an error instead of its one line
DEBUG_ENV = "MARSFLAP_DEBUG"


class _HelpFormatter(argparse.HelpFormatter):
    """Help text wrapped at blanks only: model names such as navier-stokes-v3 stay whole."""

    def _split_lines(self, text, width):
        import textwrap
        return textwrap.wrap(self._whitespace_matcher.sub(" ", text).strip(), width, break_on_hyphens=False)


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose usage errors are one line (and whose sub-parsers are the same class), with
    help wrapped at blanks only (:class:`_HelpFormatter`)."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {one_line(message)} (see {self.prog} --help)\n")


def one_line(text):
    """``text`` with its line breaks and runs of blanks collapsed: CLI errors are one line."""
    return " ".join(str(text).split())


#: the prefix OpenMDAO puts before a component's error ("'sizing.geometry' <class WingGeometry>:
#: Error calling compute(), "): it names model internals, not what the user gave
_OPENMDAO_PREFIX = re.compile(r"^'[^']*' <class \w+>: Error calling \w+\(\), ")


def error_message(err):
    """The one-line message the CLI prints for a user error."""
    return _OPENMDAO_PREFIX.sub("", one_line(err))


def user_errors():
    """The exception types the CLI reports as one-line errors (exit 2): bad input and files
    (ValueError, OSError: missing or corrupt files, BadZipFile), a missing optional dependency
    (ImportError: the message names the extra to install) and failed analyses (om.AnalysisError)."""
    import zipfile
    import openmdao.api as om
    return (ValueError, OSError, ImportError, zipfile.BadZipFile, om.AnalysisError)


def build_parser():
    from .physics.mass_budget import MISSION_DEFAULTS
    from .physics.power import POWER_MODEL_DEFAULT, POWER_MODELS
    from .surrogate.registry import DEFAULT_MODEL, MODELS
    parser = _Parser(prog="marsflap", description="Size bioinspired flapping-wing vehicles "
                     "to hover on Mars (Pohly et al. 2021) with OpenMDAO.")
    parser.add_argument("--debug", action="store_true",
                        help=f"show the full traceback of an error (or set {DEBUG_ENV}=1)")
    sub = parser.add_subparsers(dest="command")

    size = sub.add_parser("size", help="size a vehicle (default: the paper's 10 g, AR 4, k 0.2)")
    size.add_argument("--mass", type=parse_mass, default=0.01, help="vehicle mass, e.g. 10g or 0.5kg (default 10g)")
    size.add_argument("--aspect-ratio", type=float, default=4.0, help="single-wing aspect ratio (default 4)")
    size.add_argument("--reduced-frequency", type=float, default=0.2, help="reduced frequency k (default 0.2)")
    size.add_argument("--mach-max", type=float, default=0.1, help="wing-tip Mach limit (default 0.1)")
    size.add_argument("--atmosphere", default="mars-paper", help="mars-paper, mars-glenn or earth-isa")
    size.add_argument("--altitude", type=float, default=None,
                      help="altitude in m (mars-glenn, earth-isa; default 0); an error with mars-paper")
    size.add_argument("--k-convention", default="paper", choices=["paper", "consistent"],
                      help="eq. 13 as printed (paper) or consistent with Table 1")
    size.add_argument("--surrogate", default="default",
                      help=f"surrogate model: a registered name ({', '.join(sorted(MODELS))}; default "
                           f"{DEFAULT_MODEL}) or the directory of a model trained with marsflap train")
    size.add_argument("--power-surrogate", default=None,
                      help="model of the aerodynamic power coefficients (default: --surrogate's)")
    size.add_argument("--domain-check", default="raise", choices=["raise", "warn", "ignore"],
                      help="a design whose converged (AR, k, Re) lies outside the surrogate's training domain: "
                           "raise an error (default), warn and extrapolate, or ignore it; the out-of-domain "
                           "flag is reported in every mode")
    size.add_argument("--battery-fraction", type=float, default=0.5,
                      help="battery mass / vehicle mass for the flight time (default 0.5)")
    size.add_argument("--inertia", default="paper",
                      help="inertial power model: paper (I_phi = m_w R^2/4, I_alpha = m_w c_root^2/4, default) "
                           "or rigid-body (Lagrangian with product of inertia)")
    size.add_argument("--power-model", default=POWER_MODEL_DEFAULT, choices=list(POWER_MODELS),
                      help="upper-bound: the four positive parts summed; eq16-18: the positive part of each axis' "
                           "summed power from phase-resolved moments (--phase-surrogate) "
                           f"(default {POWER_MODEL_DEFAULT})")
    size.add_argument("--phase-surrogate", default=None,
                      help="model with phase-resolved networks for --power-model eq16-18 (e.g. quasi-steady)")
    size.add_argument("--local-mach-limit", type=float, default=0.3,
                      help="flag designs whose cycle-maximum Mach number over the wing exceeds this "
                           "(default 0.3, the incompressibility bound)")
    size.add_argument("--lift-margin", type=parse_lift_margin, default=1.0, metavar="M|band", help=LIFT_MARGIN_HELP)
    size.add_argument("--pitch-amplitude", type=parse_angle, default=None, metavar="ANGLE",
                      help="pitch amplitude A of eq. 4 with its unit, e.g. 40deg or 0.7rad (default: the paper's "
                           "45deg); a surrogate trained only at the paper's kinematics refuses other values (use "
                           "e.g. --surrogate quasi-steady-kinematics, low fidelity)")
    size.add_argument("--delta", type=_positive("delta"), default=None,
                      help="pitch rotation shape delta of eq. 4 (0: sinusoid, large: square wave; default the "
                           "paper's 2); as --pitch-amplitude, only with a surrogate that takes it")
    size.add_argument("--json", action="store_true", help="print one JSON object")
    size.set_defaults(func=_size)

    train = sub.add_parser("train", help="retrain the surrogate networks from a data set (needs torch)")
    train.add_argument("--dataset", required=True, help="data set CSV or JSON (marsflap format)")
    train.add_argument("--out", required=True, help="directory for the trained model")
    train.add_argument("--outputs", default=None, help="comma-separated outputs (default: all it has)")
    train.add_argument("--members", type=int, default=5, help="ensemble size (default 5)")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--n-test", type=int, default=25, help="held-out cases if the data set has no split")
    train.add_argument("--adam-steps", type=int, default=1500)
    train.set_defaults(func=_train)

    dataset = sub.add_parser("dataset", help="generate a training data set")
    dataset.add_argument("source", choices=["quasi-steady"])
    dataset.add_argument("--out", required=True)
    dataset.add_argument("--levels", type=int, default=5, help="grid levels per input (default 5: 125 cases)")
    dataset.set_defaults(func=_dataset)

    opt = sub.add_parser("optimise", help="choose AR, k and the tip Mach number of a vehicle of given mass: "
                         "min specific power or max flight time at a payload (SLSQP on analytic totals)")
    opt.add_argument("--mass", type=parse_mass, default=0.01, help="vehicle mass, e.g. 10g or 0.5kg (default 10g)")
    opt.add_argument("--objective", choices=["specific-power", "flight-time"], default="specific-power",
                     help="minimise the specific power <P>/m (eq. 19, default) or maximise the flight time "
                          "(eq. 21) with at least --payload")
    opt.add_argument("--payload", type=parse_mass, default=None, help="required payload for flight-time, e.g. 3g")
    opt.add_argument("--mach-max", type=_mach("mach-max"), default=0.1,
                     help="tip Mach limit (eq. 8; default 0.1, the paper's): the upper bound of the free tip Mach "
                          "number, or its value with --fixed-mach")
    opt.add_argument("--fixed-mach", action="store_true",
                     help="hold the tip Mach number at --mach-max (the paper's equality) instead of choosing it")
    opt.add_argument("--max-span", type=parse_length, default=None,
                     help="packaging limit on the wing span R (one wing, root to tip), e.g. 30cm (default none)")
    opt.add_argument("--min-frequency", type=parse_frequency, default=None,
                     help="lowest allowed flapping frequency, e.g. 5Hz (default none)")
    opt.add_argument("--max-frequency", type=parse_frequency, default=None,
                     help="highest allowed flapping frequency, e.g. 100Hz (default none)")
    opt.add_argument("--max-local-mach", type=_mach("max-local-mach"), default=None,
                     help="limit on the cycle-maximum Mach number over the wing, flap and pitch (default none)")
    opt.add_argument("--re-max", type=_positive("re-max"), default=1e4,
                     help="upper limit of Re (default 10000, the insect regime; the training domain also bounds it)")
    opt.add_argument("--flexible", action="store_true", help="use the idealised flexible-wing power")
    opt.add_argument("--inertia", default="paper", choices=["paper", "rigid-body"], help="inertial power model")
    opt.add_argument("--driver", default="SLSQP", choices=["SLSQP", "IPOPT"],
                     help="ScipyOptimizeDriver SLSQP (default) or IPOPT through casadi")
    opt.add_argument("--free-kinematics", action="store_true",
                     help="also choose the pitch amplitude A (25-65 deg) and the rotation shape delta (0.5-5) of "
                          "eq. 4, within the surrogate's training domain; needs a five-input model, e.g. "
                          "--surrogate quasi-steady-kinematics (LOW FIDELITY)")
    opt.add_argument("--surrogate", default="default", help="surrogate model (as for size)")
    opt.add_argument("--json", action="store_true", help="print one JSON object (with the binding constraints)")
    opt.set_defaults(func=_optimise)

    mission = sub.add_parser("mission", help="size the lightest vehicle for a payload and a flight time "
                             "(mass budget closed by a Newton loop around the hover sizing)")
    mission.add_argument("--payload", type=parse_mass, required=True, help="payload mass, e.g. 5g")
    mission.add_argument("--flight-time", type=parse_time, required=True, help="hover time, e.g. 10min, 90s")
    mission.add_argument("--aspect-ratio", type=float, default=MISSION_DEFAULTS["aspect_ratio"],
                         help=f"single-wing aspect ratio (default {MISSION_DEFAULTS['aspect_ratio']:g})")
    mission.add_argument("--reduced-frequency", type=float, default=MISSION_DEFAULTS["reduced_frequency"],
                         help=f"reduced frequency k (default {MISSION_DEFAULTS['reduced_frequency']:g})")
    mission.add_argument("--eta", type=_fraction("eta"), default=MISSION_DEFAULTS["eta"],
                         help="elastic fraction of the inertial torque, both axes: 0 rigid, 1 the paper's "
                              "idealised flexible wing (default 1)")
    mission.add_argument("--eta-flap", type=_fraction("eta-flap"), default=None, help="eta of the flap axis")
    mission.add_argument("--eta-pitch", type=_fraction("eta-pitch"), default=None, help="eta of the pitch axis")
    mission.add_argument("--actuator", default=MISSION_DEFAULTS["actuator"],
                         help="actuator class: bldc-gearbox (default), brushed-dc-gearmotor, piezo-bimorph, em-resonant")
    mission.add_argument("--avionics-mass", type=parse_mass, default=None, help="avionics mass (default 1.9g)")
    mission.add_argument("--structure-fraction", type=_fraction("structure-fraction"), default=None,
                         help="structure mass / gross mass (default 0.15)")
    mission.add_argument("--specific-power", type=_positive("specific-power"), default=None,
                         help="actuator peak specific power in W/kg (default: the actuator class's)")
    mission.add_argument("--torque-density", type=_positive("torque-density"), default=None,
                         help="actuator torque per mass at the wing root in N m/kg (default: the class's)")
    mission.add_argument("--efficiency", type=_fraction("efficiency"), default=None,
                         help="electrical-to-mechanical efficiency (default: the class's)")
    mission.add_argument("--optimise", action="store_true",
                         help="minimise the gross mass over AR in [2, 6], k in [0.2, 0.6] (SLSQP from the lightest "
                              "point of a 3 x 3 grid; --aspect-ratio/--reduced-frequency ignored) and the tip Mach "
                              "number in [0.02, --mach-max] (a 1-D search around the fixed-M optimisation)")
    mission.add_argument("--fixed-mach", action="store_true",
                         help="with --optimise: hold the tip Mach number at --mach-max (the paper's equality) "
                              "instead of choosing it")
    mission.add_argument("--lift-margin", type=parse_lift_margin, default=1.0, metavar="M|band",
                         help=LIFT_MARGIN_HELP)
    mission.add_argument("--mach-max", type=_mach("mach-max"), default=0.1,
                         help="tip Mach number (eq. 8; default 0.1, the paper's); with --optimise the upper limit "
                              "of the chosen one (its value with --fixed-mach)")
    mission.add_argument("--max-span", type=parse_length, default=None,
                         help="with --optimise: packaging limit on the wing span R (one wing), e.g. 30cm")
    mission.add_argument("--min-frequency", type=parse_frequency, default=None,
                         help="with --optimise: lowest allowed flapping frequency, e.g. 5Hz")
    mission.add_argument("--max-frequency", type=parse_frequency, default=None,
                         help="with --optimise: highest allowed flapping frequency, e.g. 100Hz")
    mission.add_argument("--surrogate", default="default",
                         help=f"surrogate model: a registered name ({', '.join(sorted(MODELS))}; default "
                              f"{DEFAULT_MODEL}) or a model directory (A and delta at the paper's 45 deg and 2)")
    mission.add_argument("--pitch-amplitude", type=parse_angle, default=None, metavar="ANGLE",
                         help="pitch amplitude A of eq. 4 with its unit (default the paper's 45deg); needs a "
                              "five-input --surrogate, e.g. quasi-steady-kinematics (LOW FIDELITY)")
    mission.add_argument("--delta", type=_positive("delta"), default=None,
                         help="pitch rotation shape delta of eq. 4 (default the paper's 2); as --pitch-amplitude")
    mission.add_argument("--free-kinematics", action="store_true",
                         help="with --optimise: also choose A and delta (from --pitch-amplitude/--delta or the "
                              "paper's), within the surrogate's training domain; needs a five-input --surrogate")
    mission.add_argument("--json", action="store_true", help="print one JSON object")
    mission.set_defaults(func=_mission)

    from .n2 import add_n2_parser
    from .cfd.cli import add_ns_parser
    add_n2_parser(sub)
    add_ns_parser(sub)
    return parser


def main(argv=None):
    """Run the command line; returns the exit status: 0 ok, 2 a user error (one line on stderr:
    ``marsflap COMMAND: error: ...``), 1 an unexpected error (one line naming its type), 130
    interrupted.  With ``--debug`` or ``MARSFLAP_DEBUG=1`` errors raise with their traceback."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        args = parser.parse_args(argv + ["size"])
    debug = args.debug or os.environ.get(DEBUG_ENV, "") not in ("", "0")
    prefix = f"marsflap {args.command}"
    try:
        return args.func(args)
    except BrokenPipeError:        # stdout closed early (``marsflap size | head``): not an error to report
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except KeyboardInterrupt:
        if debug:
            raise
        print(f"{prefix}: interrupted", file=sys.stderr)
        return 130
    except user_errors() as err:
        if debug:
            raise
        print(f"{prefix}: error: {error_message(err)}", file=sys.stderr)
        return 2
    except Exception as err:       # a bug: still one line, with the way to the traceback
        if debug:
            raise
        print(f"{prefix}: internal error: {type(err).__name__}: {one_line(err)} "
              f"(rerun with --debug or {DEBUG_ENV}=1 for the traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
