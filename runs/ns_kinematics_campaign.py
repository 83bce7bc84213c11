"""The five-input NS campaign over (AR, k, Re, A, delta) (issue 22, item 1): plan, run, fit, next,
status, and ``auto`` (the one resumable command); the steps are ``marsflap.campaign.kinematics_campaign``.

Usage: python runs/ns_kinematics_campaign.py auto --commit --stop-at HH:MM [--n-procs 2] [--batch-size 16]
"""

import sys
from pathlib import Path

from _common import commit_or_warn
from marsflap.campaign import kinematics_campaign as kc

HERE = Path(__file__).resolve().parent
WHERE = kc.Locations(results=HERE / "results" / "ns_kinematics", out=HERE.parent / "out" / "ns_kinematics",
                     v2_records=HERE / "results" / "ns_database_v2" / "cases",
                     correction=HERE / "results" / "mesh_correction_v3" / "correction.json",
                     reference_ladders=HERE / "results" / "resolution_study")


def main(argv=None):
    return kc.main(argv, WHERE, commit=lambda items, msg: commit_or_warn(items, msg, cwd=HERE.parent))


if __name__ == "__main__":
    sys.exit(main())
