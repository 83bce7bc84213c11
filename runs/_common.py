"""Shared helpers of the run scripts (``runs/``) and the benchmarks (``bench/``, which put ``runs/``
on ``sys.path``): the sized design the NS scripts verify, the scripts' output folders and figure
command line, JSON/CSV writers, machine information and run context of the benchmarks, and the git
commits and deadlines of the long (resumable) NS batches.

This is run-script tooling, not library code: the installed ``marsflap`` package never runs git
(``tests/test_architecture.py``); the scripts here may (:func:`git_commit`, :func:`run_context`).

The design comes from the sizing group ``marsflap.groups.hover_sizing.HoverSizing`` (surrogate
<CL>, Newton-solved lift = weight) when it is importable.  ``fixed_cl`` instead sizes with a given
<CL> through the same physics functions (eq. 8-14 of Pohly et al. 2021), so that a study can pin
its design independently of the surrogate's current weights.
"""

import datetime
import json
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

from marsflap.physics import atmosphere, wing
from marsflap.cfd.design import design_from_sizing

HERE = Path(__file__).resolve().parent


def sized_design(mass=0.01, aspect_ratio=4.0, k=0.2, fixed_cl=None, convention="paper"):
    """(design, info): the dimensional design and a dict of the sizing outputs used."""
    if fixed_cl is None:
        from marsflap.groups.problem import solve_problem

        os.environ.setdefault("OPENMDAO_REPORTS", "0")
        prob = solve_problem("sizing", {"mass": mass, "aspect_ratio": aspect_ratio, "reduced_frequency": k})
        v = {n: float(prob.get_val(n)[0]) for n in
             ("Re", "CL", "c", "R", "S", "f", "Phi", "U_ref", "rho", "mu", "g")}
        v["source"] = "HoverSizing (surrogate)"
    else:
        o, _ = atmosphere.mars_paper(0.0)
        _, u_ref = wing.tip_speed(0.1, float(o["a"]))
        rho, mu, g = float(o["rho"]), float(o["mu"]), float(o["g"])
        Re = wing.explicit_reynolds(mass, g, rho, mu, u_ref, aspect_ratio, fixed_cl)
        geo = wing.wing_geometry(Re, mu, rho, u_ref, aspect_ratio)
        Phi = wing.flap_amplitude(k, aspect_ratio, convention)
        f = wing.flap_frequency(u_ref, Phi, geo["R2"])
        v = {"Re": float(Re), "CL": float(fixed_cl), "c": float(geo["c"]), "R": float(geo["R"]),
             "S": float(geo["S"]), "f": float(f), "Phi": float(Phi), "U_ref": u_ref,
             "rho": rho, "mu": mu, "g": g, "source": f"physics functions with fixed <CL> = {fixed_cl}"}
    v.update(mass=mass, aspect_ratio=aspect_ratio, k=k, Phi_deg=math.degrees(v["Phi"]))
    d = design_from_sizing(v["c"], v["R"], v["f"], v["Phi"], v["rho"], v["mu"], v["U_ref"],
                           mass=mass, g=v["g"],
                           label=f"m={mass} kg AR={aspect_ratio} k={k} ({v['source']})")
    return d, v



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


def save_figure(fig, path, docs_dir=None, dpi=130):
    """Lay out, write and close a matplotlib figure; with ``docs_dir`` also copy it there (the
    reference figures in docs/figures/).  Returns ``path``."""
    import shutil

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


def run_context(surrogate="default"):
    """When, at which commit, with which surrogate and under which default power model (HoverVehicle's)
    a benchmark ran: stored beside its result so a recorded number says which model produced it.  The commit is that of the checkout holding these
    scripts (``git rev-parse`` run here, in run-script tooling: the library never runs git)."""
    from marsflap.physics.power import POWER_MODEL_DEFAULT
    from marsflap.surrogate.registry import describe

    info = {"date_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M"),
            "surrogate": surrogate, "surrogate_label": describe(surrogate),
            "power_model_default": POWER_MODEL_DEFAULT}
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              cwd=HERE)
        if head.returncode == 0:
            info["git_commit"] = head.stdout.strip()
    except OSError:
        pass
    return info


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
    import csv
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


def git_commit(paths, message, cwd=None, attempts=20):
    """``git add`` and commit only ``paths`` (retrying while another commit holds index.lock).
    Returns True when a commit was made, False when there was nothing to commit.  Used by the
    long NS batches, which commit each case as it lands so a stopped session loses nothing."""
    paths = [str(p) for p in paths]
    for i in range(attempts):
        add = subprocess.run(["git", "add", "--", *paths], cwd=cwd, capture_output=True, text=True)
        if add.returncode == 0:
            diff = subprocess.run(["git", "diff", "--cached", "--quiet", "--", *paths], cwd=cwd)
            if diff.returncode == 0:
                return False
            com = subprocess.run(["git", "commit", "-q", "-m", message, "--", *paths], cwd=cwd,
                                 capture_output=True, text=True)
            if com.returncode == 0:
                return True
            err = com.stderr
        else:
            err = add.stderr
        if "index.lock" not in err:
            raise RuntimeError(f"git commit of {paths} failed: {err.strip()}")
        time.sleep(1.0 + 0.5 * i)
    raise RuntimeError(f"git commit of {paths}: index.lock still held after {attempts} attempts")


def parse_stop_at(text):
    """'HH:MM' (UTC, today) -> epoch seconds."""
    if text is None:
        return None
    try:
        hh, mm = (int(x) for x in text.split(":"))
        if not (0 <= hh < 24 and 0 <= mm < 60):
            raise ValueError
    except ValueError:
        raise ValueError(f"stop-at = {text!r} must be a time of day HH:MM (UTC), 00:00 to 23:59") from None
    now = datetime.datetime.now(datetime.timezone.utc)
    t = now.replace(hour=hh, minute=mm, second=0, microsecond=0)
    return t.timestamp()
