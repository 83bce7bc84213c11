"""What a mission needs from its actuators (issue 20 item 4): the feasibility map of a mission in the
technology plane (actuator specific power x torque density, at stated efficiencies), the least specific
power and torque density that close a set of missions, and a tornado of the gross mass over the mass
budget's unsourced inputs.

Logic: :mod:`marsflap.explore.technology_study` and :mod:`marsflap.explore.mission_technology` (one open-loop MissionBudget run over a design grid x
gross masses, then the budget's own functions for every technology point; closed-loop re-solves for the
tornado and for checks of the map).

Writes technology_map.png, tornado.png, technology_map.csv, least_technology.csv, map_checks.csv,
tornado.csv, summary.json and summary.md to OUT.
"""

import argparse
import os
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

from marsflap.campaign.run_outputs import write_csv, write_json  # noqa: E402
from marsflap.explore.mission_plots import plot_map, plot_tornado  # noqa: E402
from marsflap.explore.technology_study import technology_study  # noqa: E402

NAME = "mission_technology"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=f"runs/results/{NAME}")
    ap.add_argument("--quick", action="store_true", help="small grids (tests)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tables, plots, summary, md = technology_study(args.quick)
    for name, columns in tables.items():
        write_csv(out / name, columns)
    plot_map(*plots["map"][:4], out / "technology_map.png", plots["map"][4])
    plot_tornado(*plots["tornado"][:2], out / "tornado.png", plots["tornado"][2])
    from _common import run_context
    summary["context"] = run_context()
    write_json(out / "summary.json", summary)
    (out / "summary.md").write_text(md)
    print(f"wrote {out} in {summary['runtime_s']:.0f} s")
    return summary


if __name__ == "__main__":
    main()
