"""The 36-case design space of Pohly et al. (2021), Table 3, and its Table 4 (the 1 g and 10 g Mars
designs beside a bumblebee and a hummingbird): the tables of :mod:`marsflap.explore.design_space`,
which says what they hold and where the animals' data come from.

Writes design_space.csv, design_space.md, table4.csv and table4.md under OUT.
"""

import argparse
import os
import sys

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import numpy as np  # noqa: E402

from marsflap.campaign.run_outputs import output_dir, write_csv  # noqa: E402
from marsflap.explore.design_space import PAPER_MASSES_KG, design_space_files  # noqa: E402


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default=None, help="output folder (default out/design_space_table)")
    p.add_argument("--battery-fraction", type=float, default=0.5,
                   help="battery mass fraction mu = m_b/m of eq. 21, in [0, 1] (default 0.5)")
    p.add_argument("--reduced", action="store_true", help="masses 1 g and 1 kg only (tests)")
    a = p.parse_args(argv)
    if not 0.0 <= a.battery_fraction <= 1.0:
        p.error(f"--battery-fraction = {a.battery_fraction:g} is outside the allowed range [0, 1]")
    return a


def main(argv=None):
    a = parse_args(argv)
    out = output_dir("design_space_table", a.out)
    masses = (1e-3, 1.0) if a.reduced else PAPER_MASSES_KG
    files, res = design_space_files(masses, a.battery_fraction)
    for name, content in files.items():
        if name.endswith(".csv"):
            write_csv(out / name, content)
        else:
            (out / name).write_text(content)
    n = len(res["mass"])
    print(f"{n} designs; battery fraction {a.battery_fraction:g}; "
          f"P* {np.min(res['P_specific']):.3g}-{np.max(res['P_specific']):.3g} W/kg; "
          f"t_f {np.min(res['flight_time']):.3g}-{np.max(res['flight_time']):.3g} min")
    print(f"wrote design_space.csv/.md and table4.csv/.md under {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
