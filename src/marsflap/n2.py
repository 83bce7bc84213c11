"""The N2 diagram of the vehicle model: ``marsflap n2`` (through :func:`add_n2_parser`) or
``python -m marsflap.n2``.

The page shows the data flow of HoverVehicle (atmosphere -> tip speed -> the Newton-solved
``lift_balance`` loop (<CL> and the balance) -> wing geometry -> lift -> kinematics -> domain check -> power coefficients -> power -> endurance) with
the solvers of each group (the loop's ``NL: Newton``, a SizingNewtonSolver, and ``LN: Direct``).
"""

import argparse
import os
import sys
from pathlib import Path

#: the Newton-solved group of the sizing loop, as its path appears in the N2 of the vehicle
NEWTON_GROUP = "vehicle.sizing.lift_balance"


def write_n2(outfile="out/n2/marsflap_n2.html", num_nodes=1, model="vehicle", atmosphere="mars-paper",
             title=None):
    """Set up the vehicle (or sizing) model and write its N2 HTML to ``outfile``; returns its path."""
    import openmdao.api as om

    from .explore.doe import vehicle_problem
    if int(num_nodes) < 1:
        raise ValueError(f"num_nodes = {num_nodes!r} must be a positive integer")
    outfile = Path(outfile).resolve()
    outfile.parent.mkdir(parents=True, exist_ok=True)
    prob = vehicle_problem(int(num_nodes), model=model, atmosphere=atmosphere, domain_check="warn")
    prob.setup()
    prob.final_setup()
    om.n2(prob, outfile=str(outfile), show_browser=False,
          title=title or f"marsflap {model} (num_nodes = {num_nodes}, {atmosphere})")
    return outfile


def read_n2_model(path):
    """The model data embedded in an N2 page (OpenMDAO stores it as base64 zlib-compressed JSON in
    ``var compressedModel = "..."``); returns the decoded dict (``tree``, ``connections_list``, ...)."""
    import base64
    import json
    import re
    import zlib
    html = Path(path).read_text()
    m = re.search(r'var compressedModel = "([^"]+)"', html)
    if not m:
        raise ValueError(f"{path} holds no N2 model data (no 'compressedModel')")
    return json.loads(zlib.decompress(base64.b64decode(m.group(1))).decode())


def find_system(tree, path):
    """The node of the N2 ``tree`` at the dotted system ``path`` (KeyError if absent)."""
    node = tree
    for part in path.split("."):
        kids = {c["name"]: c for c in node.get("children", []) if c.get("type") in ("subsystem", "root", None)
                or "children" in c}
        if part not in kids:
            raise KeyError(f"no system {part!r} under {node.get('name')!r} (path {path!r})")
        node = kids[part]
    return node


def add_n2_parser(subparsers):
    """Add the ``n2`` sub-command to an argparse ``subparsers`` object (for ``marsflap`` of cli.py);
    the parsed namespace carries ``func`` = :func:`handle_n2`."""
    p = subparsers.add_parser("n2", help="write the N2 diagram (HTML) of the vehicle model",
                              description="Write the N2 diagram of HoverVehicle (or HoverSizing) as HTML.")
    p.add_argument("--out", default="out/n2/marsflap_n2.html", help="HTML file to write")
    p.add_argument("--model", choices=("vehicle", "sizing"), default="vehicle",
                   help="HoverVehicle (sizing + power + endurance) or HoverSizing alone")
    p.add_argument("--num-nodes", type=int, default=1, help="designs in the vectorised model")
    p.add_argument("--atmosphere", default="mars-paper", choices=("mars-paper", "mars-glenn", "earth-isa"))
    p.set_defaults(func=handle_n2)
    return p


def handle_n2(args):
    os.environ.setdefault("OPENMDAO_REPORTS", "0")
    path = write_n2(args.out, args.num_nodes, args.model, args.atmosphere)
    print(f"N2 diagram written to {path}")
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m marsflap.n2")
    sub = parser.add_subparsers(dest="command", required=True)
    add_n2_parser(sub)
    args = parser.parse_args(["n2", *(sys.argv[1:] if argv is None else argv)])
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
