"""Mission feasibility: which payload x flight-time missions close a mass budget on Mars, for rigid,
partially elastic and flexible wings; the minimum-mass design of one mission checked against a grid;
the actuator class as a discrete choice; sanity numbers against Dunne et al. 2020 and Ingenuity.

The study and its input sets are ``marsflap.explore.mission_feasibility``; this script writes its
tables and draws the figure.

Writes mission_feasibility.png, feasibility_map.csv, verification.csv, optimum.csv, optimum_grid.csv,
actuator_doe.csv, required_specific_power.csv, comparison.csv and summary.json to OUT.
"""

import argparse
import os
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

from marsflap.campaign.run_outputs import write_csv, write_json  # noqa: E402
from marsflap.explore.mission_feasibility import feasibility_study  # noqa: E402
from marsflap.explore.mission_plots import plot_feasibility  # noqa: E402

NAME = "mission_feasibility"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=f"runs/results/{NAME}")
    ap.add_argument("--quick", action="store_true", help="small maps and grids (tests)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tables, messages, maps, summary = feasibility_study(args.quick)
    for name, columns in tables.items():
        write_csv(out / name, columns)
    (out / "actuator_doe_messages.txt").write_text(messages)
    plot_feasibility(maps["maps"], maps["payloads"], maps["times"], out / f"{NAME}.png")
    write_json(out / "summary.json", summary)
    print(f"wrote {out} in {summary['runtime_s']:.0f} s")
    return summary


if __name__ == "__main__":
    main()
