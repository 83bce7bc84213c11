"""The ``marsflap`` command line.

    marsflap size [--mass 10g] [--aspect-ratio 4] [--reduced-frequency 0.2] [--json]
    marsflap train --dataset DATA.csv --out DIR        # retrain networks from any data set
    marsflap dataset quasi-steady --out DIR            # generate the quasi-steady training set
    marsflap ns run CASE_DIR                           # Navier-Stokes verification (OpenFOAM)
    marsflap n2 --out n2.html                          # N2 diagram of the vehicle model
    marsflap mission --payload 5g --flight-time 10min [--optimise] [--json]   # size for a mission

With no arguments, ``marsflap size`` sizes the paper's showcase vehicle (10 g, AR 4, k 0.2).
"""

import argparse
import json
import os
import re
import sys

from .cli_arguments import _fraction, _positive, parse_mass, parse_time


def _mission(args):
    from .explore.mission import format_budget, minimise_gross_mass, mission_report, solve_mission
    from .physics.mass_budget import actuator_class
    from .surrogate.registry import describe
    actuator_class(args.actuator)
    eta_flap = args.eta if args.eta_flap is None else args.eta_flap
    eta_pitch = args.eta if args.eta_pitch is None else args.eta_pitch
    inputs = {"eta_flap": eta_flap, "eta_pitch": eta_pitch}
    if args.avionics_mass is not None:
        inputs["m_avionics"] = args.avionics_mass
    if args.structure_fraction is not None:
        inputs["structure_fraction"] = args.structure_fraction
    for name in ("specific_power", "torque_density", "efficiency"):
        if getattr(args, name) is not None:
            inputs[name] = getattr(args, name)
    if args.optimise:
        res = minimise_gross_mass(args.payload, args.flight_time, actuator=args.actuator, **inputs)
        rec = res["report"]
        rec["optimised"] = {"success": res["success"], "iterations": res["iterations"]}
    else:
        prob = solve_mission(args.payload, args.flight_time, args.aspect_ratio, args.reduced_frequency,
                             actuator=args.actuator, **inputs)
        rec = mission_report(prob)
    rec["actuator"] = args.actuator
    rec["actuator_overrides"] = {n: getattr(args, n) for n in ("specific_power", "torque_density", "efficiency")
                                 if getattr(args, n) is not None}
    rec["surrogate"] = describe()
    if args.json:
        print(json.dumps(rec, indent=2))
    else:
        print(format_budget(rec, args.actuator))
    return 0


#: JSON keys of ``marsflap size --json``: key -> (sizing output, units)
SIZE_KEYS = {
    "Re": ("Re", None), "CL": ("CL", None), "CL_std": ("CL_std", None),
    "R_m": ("R", "m"), "c_m": ("c", "m"), "c_root_m": ("c_root", "m"), "S_m2": ("S", "m**2"),
    "f_Hz": ("f", "Hz"), "Phi_deg": ("Phi", "deg"), "U_ref_m_s": ("U_ref", "m/s"),
    "U_tip_m_s": ("U_tip", "m/s"), "k_actual": ("k_actual", None), "lift_per_wing_N": ("lift", "N"),
    "rho_kg_m3": ("rho", "kg/m**3"), "mu_Pa_s": ("mu", "Pa*s"), "g_m_s2": ("g", "m/s**2"),
}


def size_key_value(res, name, unit):
    """The first design's ``name`` of a :func:`~marsflap.explore.sizing.size_design` result (in the
    units of SIZING_OUTPUTS) in ``unit``, the unit its SIZE_KEYS key names (None: dimensionless)."""
    from .explore.sizing import SIZING_OUTPUTS
    value, have = float(res[name][0]), SIZING_OUTPUTS[name]
    if (have is None) != (unit is None):
        raise ValueError(f"SIZE_KEYS: {name} is {have!r} in size_design but {unit!r} in its JSON key")
    if unit is None or unit == have:
        return value
    import openmdao.api as om
    return float(om.convert_units(value, have, unit))


def _has_power_model():
    try:
        from .groups import hover_vehicle  # noqa: F401  (the power model, when installed)
    except ImportError:
        return False
    return True


#: the domain-check hint of the API (an option) and of the command line (a flag)
DOMAIN_HINT = ("Set domain_check='warn' to accept extrapolation.",
               "Use --domain-check warn to accept extrapolation.")


def _size(args):
    import openmdao.api as om
    from .api import size_design
    from .surrogate.registry import describe, missing_output_message
    power = _has_power_model()
    power_missing = None
    if power and args.power_model == "upper-bound":   # eq16-18 takes the aerodynamic terms from the phase model
        # a model trained on only some outputs still sizes; the power model says what it lacks
        power_model = args.power_surrogate or args.surrogate
        power_missing = missing_output_message(power_model, ("CP_aero_flap", "CP_aero_pitch"), "the power model")
        if power_missing and args.power_surrogate:
            raise ValueError(f"--power-surrogate: {power_missing}")
        if power_missing:
            power_missing += "; give a model that has them with --power-surrogate (e.g. navier-stokes)"
        power = power_missing is None
    phase = args.phase_surrogate or args.power_surrogate or args.surrogate     # eq16-18's moments
    if power and args.power_model == "eq16-18":       # the phase model must exist
        from .surrogate.phase_model import MANIFEST, has_phase_model
        if not has_phase_model(phase):
            power_missing = (f"surrogate model {phase!r} has no phase-resolved networks ({MANIFEST}), which the "
                             "power model eq16-18 needs")
            if args.phase_surrogate:
                raise ValueError(f"--phase-surrogate: {power_missing}")
            power_missing += ("; give a model that has them with --phase-surrogate (e.g. navier-stokes-v2) or "
                              "use --power-model upper-bound")
            power = False
    try:
        res = size_design(args.mass, args.aspect_ratio, args.reduced_frequency, mach_max=args.mach_max,
                          atmosphere=args.atmosphere, altitude=args.altitude, k_convention=args.k_convention,
                          surrogate=args.surrogate, domain_check=args.domain_check, power=power,
                          battery_fraction=args.battery_fraction, power_surrogate=args.power_surrogate,
                          inertia=args.inertia, local_mach_limit=args.local_mach_limit,
                          power_model=args.power_model, phase_surrogate=args.phase_surrogate)
    except om.AnalysisError as err:         # the API's option, as the flag that sets it here
        raise om.AnalysisError(str(err).replace(*DOMAIN_HINT)) from err
    record = {"mass_kg": args.mass, "aspect_ratio": args.aspect_ratio, "reduced_frequency": args.reduced_frequency,
              "mach_max": args.mach_max, "atmosphere": args.atmosphere, "k_convention": args.k_convention}
    if args.altitude is not None:
        record["altitude_m"] = args.altitude
    record.update({key: size_key_value(res, name, unit) for key, (name, unit) in SIZE_KEYS.items()})
    record["weight_N"] = args.mass * record["g_m_s2"]
    record["lift_to_weight"] = 2.0 * record["lift_per_wing_N"] / record["weight_N"]
    if power:
        from .groups.hover_vehicle import POWER_REPORT_KEYS
        record.update({key: float(res[key][0]) for key in POWER_REPORT_KEYS})
        record["inertia"] = args.inertia
        record["power_model"] = args.power_model
        if args.power_model == "eq16-18":
            record["P_total_upper_bound_W"] = float(res["P_total_upper_bound_W"][0])
            from .surrogate.phase_model import load_phase_model
            record["phase_surrogate"] = load_phase_model(phase).manifest.get("label", phase)
        record.update({key: float(res[key][0]) for key in ("P_inertial_paper_W", "P_inertial_rigid_body_W")})
        record["local_mach_limit"] = float(res["local_mach_limit"])
        record["local_mach_exceeded"] = bool(res["local_mach_exceeded"][0])
    record["out_of_training_domain"] = bool(res["out_of_domain"][0])
    record["newton_iterations"] = int(res["newton_iterations"])
    record["surrogate"] = describe(args.surrogate)
    if power_missing:
        record["power_not_computed"] = power_missing
    elif power and args.power_model == "upper-bound":
        from .surrogate.registry import load_ensemble, averaging
        m = load_ensemble(args.power_surrogate or args.surrogate, "CP_aero_flap").manifest
        record["power_surrogate"] = f"{m.get('label', '?')}; means: {averaging(m)}"
    if args.json:
        print(json.dumps(record, indent=2))
    else:
        print(format_table(record))
    return 0


def format_table(record):
    """A readable two-column table of a ``size`` record."""
    rows = [("vehicle mass", f"{record['mass_kg'] * 1e3:.6g} g"),
            ("aspect ratio AR", f"{record['aspect_ratio']:g}"),
            ("reduced frequency k (input)", f"{record['reduced_frequency']:g}"),
            ("reduced frequency pi f c/U_ref (actual)", f"{record['k_actual']:.4g}"),
            ("atmosphere", record["atmosphere"]),
            ("Reynolds number Re", f"{record['Re']:.5g}"),
            ("mean lift coefficient <CL>", f"{record['CL']:.4f} +- {record['CL_std']:.1e}"),
            ("wing span R", f"{record['R_m'] * 100:.4g} cm"),
            ("mean chord c", f"{record['c_m'] * 100:.4g} cm"),
            ("wing area S (one wing)", f"{record['S_m2'] * 1e4:.4g} cm^2"),
            ("flapping frequency f", f"{record['f_Hz']:.4g} Hz"),
            ("flapping amplitude Phi", f"{record['Phi_deg']:.4g} deg"),
            ("reference speed U_ref", f"{record['U_ref_m_s']:.4g} m/s"),
            ("tip speed U_tip", f"{record['U_tip_m_s']:.4g} m/s"),
            ("lift / weight", f"{record['lift_to_weight']:.6f}"),
            ("Newton iterations", f"{record['newton_iterations']}")]
    extra = {"P_inertial_W": ("inertial power (rigid)", "W"), "P_aero_W": ("aerodynamic power", "W"),
             "P_total_W": ("total power (rigid)", "W"), "P_specific_W_per_kg": ("specific power", "W/kg"),
             "P_flexible_W": ("power, idealised flexible wing", "W"),
             "flight_time_min": ("flight time", "min"), "payload_kg": ("payload", "kg")}
    for key, (label, unit) in extra.items():
        if key in record:
            if key == "flight_time_min" and "battery_fraction" in record:
                label = f"{label} (battery fraction {record['battery_fraction']:g})"
            rows.append((label, f"{record[key]:.4g} {unit}"))
    if record.get("power_not_computed"):
        rows.append(("power and flight time", "not computed: " + record["power_not_computed"]))
    if "local_mach_max" in record:
        rows.append(("local Mach number, max over wing and cycle", f"{record['local_mach_max']:.4g}"))
        rows.append(("inertial power, paper inertia", f"{record['P_inertial_paper_W']:.4g} W"))
        rows.append(("inertial power, rigid-body inertia", f"{record['P_inertial_rigid_body_W']:.4g} W"))
        rows.append(("inertia model of the powers above", record["inertia"]))
        if record.get("power_model") == "eq16-18":
            rows.append(("power model", "eq. 16-18 per axis (phase-resolved moments: "
                                        f"{record['phase_surrogate']})"))
            rows.append(("total power, four positive parts summed (upper bound)",
                         f"{record['P_total_upper_bound_W']:.4g} W"))
        elif "power_model" in record:
            rows.append(("power model", "upper bound: the four positive parts summed"))
    if record.get("local_mach_exceeded"):
        rows.append(("WARNING", f"local Mach number {record['local_mach_max']:.3g} exceeds the limit "
                                f"{record['local_mach_limit']:g} (--local-mach-limit): compressibility"))
    if record.get("out_of_training_domain"):
        rows.append(("WARNING", "outside the surrogate's training domain (extrapolated)"))
    rows.append(("<CL> model", record["surrogate"]))
    if "power_surrogate" in record:
        rows.append(("C_P model", record["power_surrogate"]))
    width = max(len(r[0]) for r in rows)
    return "\n".join(f"{label:<{width}}  {value}" for label, value in rows)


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


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose usage errors are one line (and whose sub-parsers are the same class)."""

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
                         help="minimise the gross mass over AR in [2, 6] and k in [0.2, 0.6] (SLSQP from "
                              "the lightest point of a 3 x 3 grid; --aspect-ratio/--reduced-frequency ignored)")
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
