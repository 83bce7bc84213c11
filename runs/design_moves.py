"""How far the 36 designs of Table 3 move from one surrogate to another (issue 13, item 7): wing span
R, flapping frequency f, Reynolds number, <CL>, specific power P* and flight time, sized with
``--from`` (default: the medium-mesh model 'navier-stokes', the shipped default before v2) and with
``--to`` (e.g. 'navier-stokes-v2', trained on the mesh-corrected data).

Each side has its power model (``--from-power-model``, default 'upper-bound', the former default;
``--to-power-model``, default the same as ``--from-power-model``, so that a plain run shows what the
data alone move; 'eq16-18' takes the aerodynamic moments from the model's phase networks) and battery
fraction 0.5.  The table gives each design's values under ``--from`` and the relative change.

Usage: python runs/design_moves.py --to MODEL [--from navier-stokes] [--from-power-model upper-bound]
          [--to-power-model eq16-18] [--out runs/results/design_moves]
Writes design_moves.csv and design_moves.md to OUT.
"""

import argparse
import itertools
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import numpy as np  # noqa: E402

from marsflap.campaign.run_outputs import write_csv  # noqa: E402
from marsflap.api import size_design  # noqa: E402
from marsflap.physics.power import POWER_MODELS  # noqa: E402
from marsflap.surrogate.registry import describe  # noqa: E402

HERE = Path(__file__).resolve().parent
MASSES_KG = (1e-3, 1e-2, 1e-1, 1.0)
ASPECT_RATIOS = (2.0, 4.0, 6.0)
REDUCED_FREQUENCIES = (0.2, 0.4, 0.6)
#: compared quantities: size_design key -> label
QUANTITIES = {"R": "R (m)", "f": "f (Hz)", "Re": "Re", "CL": "<CL>", "P_specific_W_per_kg": "P* (W/kg)",
              "flight_time_min": "flight time (min)"}


def moves(model_from="navier-stokes", model_to="default", cases=None, power_from="upper-bound", power_to=None):
    """Columns: the designs, each quantity under ``model_from`` (power model ``power_from``) and its change
    (%) under ``model_to`` (``power_to``, default ``power_from``)."""
    cases = np.array(cases if cases is not None else
                     list(itertools.product(MASSES_KG, ASPECT_RATIOS, REDUCED_FREQUENCIES)), dtype=float)
    m, ar, k = cases.T
    a = size_design(m, ar, k, surrogate=model_from, power=True, domain_check="warn", power_model=power_from)
    b = size_design(m, ar, k, surrogate=model_to, power=True, domain_check="warn",
                    power_model=power_to or power_from)
    cols = {"mass_g": m * 1e3, "aspect_ratio": ar, "k": k}
    for key in QUANTITIES:
        cols[key] = np.asarray(a[key], dtype=float)
        cols[f"{key}_change_percent"] = (np.asarray(b[key], dtype=float) / cols[key] - 1.0) * 100.0
    return cols


def write_markdown(cols, path, title):
    head = ["m (g)", "AR", "k"] + [f"{v} / change" for v in QUANTITIES.values()]
    lines = [f"# {title}", "", "Written by `runs/design_moves.py`: each design's value with the first model, "
             "then the change (%) with the second.", ""]
    for key, label in QUANTITIES.items():
        ch = cols[f"{key}_change_percent"]
        lines.append(f"- {label}: change {ch.min():+.1f} to {ch.max():+.1f} % (median {np.median(ch):+.1f} %)")
    lines += ["", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for i in range(len(cols["mass_g"])):
        cells = [f"{cols['mass_g'][i]:g}", f"{cols['aspect_ratio'][i]:g}", f"{cols['k'][i]:g}"]
        cells += [f"{cols[key][i]:.4g} / {cols[key + '_change_percent'][i]:+.1f} %" for key in QUANTITIES]
        lines.append("| " + " | ".join(cells) + " |")
    Path(path).write_text("\n".join(lines) + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--from", dest="model_from", default="navier-stokes")
    ap.add_argument("--to", dest="model_to", required=True)
    ap.add_argument("--from-power-model", default="upper-bound", choices=list(POWER_MODELS))
    ap.add_argument("--to-power-model", default=None, choices=list(POWER_MODELS),
                    help="default: the same as --from-power-model")
    ap.add_argument("--out", default=str(HERE / "results" / "design_moves"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    power_to = args.to_power_model or args.from_power_model
    cols = moves(args.model_from, args.model_to, power_from=args.from_power_model, power_to=power_to)
    title = (f"Table 3 designs: {describe(args.model_from)}, power {args.from_power_model} -> "
             f"{describe(args.model_to)}, power {power_to}")
    write_csv(out / "design_moves.csv", cols)
    write_markdown(cols, out / "design_moves.md", title)
    print((out / "design_moves.md").read_text().split("\n\n| ")[0])
    return 0


if __name__ == "__main__":
    sys.exit(main())
