"""What a run script or a benchmark records beside its numbers: its output folder, JSON and CSV
files, figures, repository-relative paths, the machine it ran on and the run context (date, model,
commit).  The scripts in ``runs/`` and ``bench/`` do argument parsing, plotting and committing; the
writers they share live here.

The library never runs git: :func:`run_context` records the commit it is given (the scripts read
it with ``runs/_common.py``, which may run git).
"""

from __future__ import annotations

import csv
import datetime
import json
import os
import platform
import shutil
import sys
from pathlib import Path


def output_dir(script, out=None):
    """The one folder a run script writes to: ``out`` or ``out/<script>/`` under the current directory
    (gitignored).  Created; its absolute path is printed and returned."""
    path = Path(out) if out is not None else Path("out") / script
    path = path.resolve()
    path.mkdir(parents=True, exist_ok=True)
    print(f"{script}: writing outputs under {path}")
    return path


def figure_script_args(description, name, quick_help, argv=None):
    """The command line shared by the figure scripts (Fig. 8-11): ``--out`` (default ``out/<name>``),
    ``--quick`` (a small case for the tests) and ``--docs`` (also copy the PNG to docs/figures/).
    Returns the parsed arguments and the output folder, created."""
    import argparse

    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--out", default=f"out/{name}", help="output folder")
    ap.add_argument("--quick", action="store_true", help=quick_help)
    ap.add_argument("--docs", action="store_true", help="also copy the PNG to docs/figures/")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    return args, out


def pyplot():
    """``matplotlib.pyplot`` on the non-interactive Agg backend (the figures are written to files)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save_figure(fig, path, docs_dir=None, dpi=130):
    """Lay out, write and close a matplotlib figure; with ``docs_dir`` also copy it there (the
    reference figures in docs/figures/).  Returns ``path``."""
    import matplotlib.pyplot as plt

    path = Path(path)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    if docs_dir is not None:
        Path(docs_dir).mkdir(parents=True, exist_ok=True)
        shutil.copy(path, Path(docs_dir) / path.name)
    return path


def relative_path(path, root):
    """``path`` as a string relative to ``root`` where it lies inside it (else absolute): recorded
    summaries then name repository files, not this machine's absolute paths."""
    path = Path(path).resolve()
    try:
        return path.relative_to(Path(root).resolve()).as_posix()
    except ValueError:
        return str(path)


def write_json(path, data):
    """Write ``data`` as indented JSON (numpy scalars converted)."""
    def default(o):
        try:
            return o.item()
        except AttributeError:
            return str(o)
    Path(path).write_text(json.dumps(data, indent=2, default=default) + "\n")
    return path


def write_csv(path, columns, order=None):
    """Write a dict of equal-length columns as CSV (header = keys)."""
    keys = list(order or columns)
    n = len(columns[keys[0]])
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        for i in range(n):
            w.writerow([_fmt(columns[k][i]) for k in keys])
    return path


def _fmt(v):
    if isinstance(v, (bool, str)):
        return v
    try:
        return f"{float(v):.10g}"
    except (TypeError, ValueError):
        return str(v)


def machine_info():
    """CPU model, cores, memory, Python and library versions: stored beside every benchmark result."""
    info = {"platform": platform.platform(), "python": sys.version.split()[0],
            "processor": platform.processor() or platform.machine(), "cpu_count": os.cpu_count()}
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    info["cpu_model"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        info["affinity_cores"] = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        pass
    try:
        with open("/proc/meminfo") as fh:
            info["mem_total_kB"] = int(fh.readline().split()[1])
    except (OSError, ValueError, IndexError):
        pass
    try:
        info["load_average_1min"] = os.getloadavg()[0]
    except OSError:
        pass
    import numpy
    import openmdao
    import scipy
    info.update(numpy=numpy.__version__, scipy=scipy.__version__, openmdao=openmdao.__version__)
    return info


def run_context(surrogate="default", commit=None):
    """When, with which surrogate and under which default power model (HoverVehicle's) a benchmark
    ran, and at which commit (``commit``, read by the script: the library never runs git): stored
    beside its result so a recorded number says which model produced it."""
    from marsflap.physics.power import POWER_MODEL_DEFAULT
    from marsflap.surrogate.registry import describe

    info = {"date_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M"),
            "surrogate": surrogate, "surrogate_label": describe(surrogate),
            "power_model_default": POWER_MODEL_DEFAULT}
    if commit:
        info["git_commit"] = commit
    return info
