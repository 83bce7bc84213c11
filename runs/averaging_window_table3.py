"""Table 3 under the two averaging windows of the NS <CL> (periods 2..n against the paper's first
two periods): the table of :mod:`marsflap.explore.averaging_windows`, which says what it holds.

Writes table3_windows.csv and table3_windows.md under OUT.
"""

import argparse
import os
import sys

os.environ.setdefault("OPENMDAO_REPORTS", "0")

from marsflap.campaign.run_outputs import output_dir, write_csv  # noqa: E402
from marsflap.explore import averaging_windows as aw  # noqa: E402


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default=None, help="output folder (default out/averaging_window_table3)")
    p.add_argument("--reduced", action="store_true", help="masses 1 g and 1 kg only (tests)")
    return p.parse_args(argv)


def main(argv=None):
    a = parse_args(argv)
    out = output_dir("averaging_window_table3", a.out)
    masses = (1e-3, 1.0) if a.reduced else aw.PAPER_MASSES_KG
    cols = aw.window_comparison(masses)
    stats = aw.window_summary(cols)
    write_csv(out / "table3_windows.csv", cols)
    (out / "table3_windows.md").write_text(aw.window_markdown(cols, stats))
    for k, (lo, hi, mean) in stats.items():
        print(f"{k}: min {lo:.4g}, max {hi:.4g}, mean {mean:.4g}")
    print(f"wrote table3_windows.csv/.md under {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
