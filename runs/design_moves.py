"""How far the 36 designs of Table 3 move from one surrogate to another (issue 13, item 7): wing span
R, flapping frequency f, Reynolds number, <CL>, specific power P* and flight time, sized with
``--from`` (default: the medium-mesh model 'navier-stokes', the shipped default before v2) and with
``--to`` (e.g. 'navier-stokes-v2', trained on the mesh-corrected data).

Each side has its power model (``--from-power-model``, default 'upper-bound', the former default;
``--to-power-model``, default the same as ``--from-power-model``, so that a plain run shows what the
data alone move; 'eq16-18' takes the aerodynamic moments from the model's phase networks) and battery
fraction 0.5.  The table gives each design's values under ``--from`` and the relative change.

Writes design_moves.csv and design_moves.md to OUT.
"""

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

from marsflap.campaign.run_outputs import write_csv  # noqa: E402
from marsflap.explore.model_comparisons import design_moves, design_moves_markdown  # noqa: E402
from marsflap.physics.power import POWER_MODELS  # noqa: E402
from marsflap.surrogate.registry import describe  # noqa: E402

HERE = Path(__file__).resolve().parent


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
    cols = design_moves(args.model_from, args.model_to, power_from=args.from_power_model, power_to=power_to)
    title = (f"Table 3 designs: {describe(args.model_from)}, power {args.from_power_model} -> "
             f"{describe(args.model_to)}, power {power_to}")
    write_csv(out / "design_moves.csv", cols)
    design_moves_markdown(cols, out / "design_moves.md", title)
    print((out / "design_moves.md").read_text().split("\n\n| ")[0])
    return 0


if __name__ == "__main__":
    sys.exit(main())
