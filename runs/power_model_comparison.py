"""Power per eq. 16-18 against the four-term upper bound over the 36 designs of Table 3 (issue 13, item 6).

The designs are sized with the shipped model (m = 1, 10, 100, 1000 g; AR 2, 4, 6; k 0.2, 0.4, 0.6).
For each, with the phase-resolved aerodynamic moments of ``--phase-surrogate``:

* ``P_eq18``: eq. 15-18 on the summed axis power, <Xi(i_dot (M_in - M_aero))> per axis, both wings
  (``HoverVehicle(power_model='eq16-18')``, :mod:`marsflap.physics.axis_power`);
* ``P_upper_same``: the four positive parts summed on the SAME histories (the difference is the
  model alone);
* ``P_upper_default``: the shipped default (``power_model='upper-bound'`` with the C_P networks of
  the sizing model), the former default of ``marsflap size``;
* the flexible wing (aerodynamic part alone per axis) from the histories and from the C_P networks.

The phase model's fidelity is in the output's title (the quasi-steady one is LOW FIDELITY: its
histories are a blade-element model's, not NS).

Writes comparison_<phase>.csv and .md.
"""

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

from marsflap.campaign.run_outputs import write_csv  # noqa: E402
from marsflap.explore.model_comparisons import power_comparison_markdown, power_model_comparison  # noqa: E402
from marsflap.surrogate.phase_model import load_phase_model  # noqa: E402
from marsflap.surrogate.registry import describe  # noqa: E402

HERE = Path(__file__).resolve().parent


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--phase-surrogate", default="quasi-steady")
    ap.add_argument("--surrogate", default="default", help="model that sizes the designs")
    ap.add_argument("--out", default=str(HERE / "results" / "power_model"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cols = power_model_comparison(args.phase_surrogate, args.surrogate)
    label = load_phase_model(args.phase_surrogate).manifest.get("label", args.phase_surrogate)
    name = Path(str(args.phase_surrogate)).name.replace("-", "_")
    title = (f"Power per eq. 16-18 vs the four-term upper bound, Table 3 designs sized with {describe(args.surrogate)}; "
             f"phase-resolved moments: {label}")
    write_csv(out / f"comparison_{name}.csv", cols)
    power_comparison_markdown(cols, out / f"comparison_{name}.md", title)
    over = cols["overstatement_same_percent"]
    print(f"{len(over)} designs: the upper bound overstates eq. 16-18 by {over.min():.1f}..{over.max():.1f} % "
          f"(mean {over.mean():.1f} %); written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
