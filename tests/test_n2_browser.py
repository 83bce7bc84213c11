"""The N2 page of the vehicle renders in a real browser (headless Chromium from Debian).

The page is loaded with ``chromium --headless --dump-dom`` and the page's console is read from
stderr (``--enable-logging=stderr --v=0``).  The checks are on the DOM after N2's JavaScript ran,
not on the HTML file: the model tree must hold an SVG ``<text>`` label for every group and
component of the vehicle (names taken from the OpenMDAO model itself), the solver tree must show
``lift_balance`` solved by Newton, and the console must hold no error.  A page that failed (e.g. a
solver ``SOLVER`` name missing from N2's style table, OpenMDAO 3.45.1) holds one ``<text>`` and logs
``Uncaught TypeError: Cannot read properties of undefined (reading 'nl')``.  See
/work/shared/notes/browser.md for the measured behaviour.

Headless Chromium takes its DOM snapshot when the virtual-time budget is spent, but d3 (N2's drawing
library) finishes its transitions, which set the solver boxes' ids, sizes and labels and make the
labels visible, in ``requestAnimationFrame`` callbacks that run on the real clock: the snapshot then
catches a half-drawn tree at random.  Each loaded copy of the page therefore gets one line at the
top of ``<head>`` that routes ``requestAnimationFrame`` through ``setTimeout`` (virtual time), so the
snapshot is the settled diagram; N2's own code is unchanged.

Chromium absent: skipped with a reason locally, a failure under CI (``CI=true``, set by .ci/run,
which installs chromium from Debian).
"""

import os
import re
import shutil
import subprocess

import numpy as np
import pytest

from marsflap.n2 import NEWTON_GROUP, write_n2

BROWSER_NAMES = ("chromium", "chromium-browser")
#: animation frames on virtual time (see the module docstring)
FRAMES_ON_VIRTUAL_TIME = "<script>window.requestAnimationFrame = cb => setTimeout(() => cb(performance.now()), 16);</script>"
#: a click on N2's "Show non-linear solvers" button once the page has loaded (what a user does to
#: see the Newton solver; the default view shows the linear solvers)
SHOW_NONLINEAR_SOLVERS = """<script>window.addEventListener('load', () => setTimeout(() => {
  document.getElementById('non-linear-solver-button').dispatchEvent(new MouseEvent('click', {bubbles: true}));
}, 500));</script>"""


def _chromium():
    for name in BROWSER_NAMES:
        path = shutil.which(name)
        if path:
            return path
    if os.environ.get("CI") == "true":
        pytest.fail(f"no headless browser ({' or '.join(BROWSER_NAMES)}) on PATH under CI: .ci/run must "
                    "install chromium from Debian (apt-get install -y chromium)")
    pytest.skip(f"no {' or '.join(BROWSER_NAMES)} on PATH (apt-get install chromium); CI installs it")


def _page_copy(page, folder, after_load=""):
    """A copy of the N2 page in ``folder`` with :data:`FRAMES_ON_VIRTUAL_TIME` at the top of <head>
    and the ``after_load`` script before </body>."""
    html = page.read_text()
    head = html.index("<head>") + len("<head>")
    html = html[:head] + FRAMES_ON_VIRTUAL_TIME + html[head:]
    body = html.rindex("</body>")
    out = folder / page.name
    out.write_text(html[:body] + after_load + html[body:])
    return out


def _run_browser(browser, page, folder, *args, after_load=""):
    """Load (a copy of) ``page`` in headless Chromium with ``args``; returns (stdout, stderr)."""
    copy = _page_copy(page, folder, after_load)
    cmd = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=15000",
           "--enable-logging=stderr", "--v=0", f"--user-data-dir={folder / 'profile'}", *args, copy.as_uri()]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, f"chromium exited {proc.returncode}: {proc.stderr[-2000:]}"
    return proc.stdout, proc.stderr


def _console_errors(stderr):
    """The page's console messages that are errors (uncaught exceptions, console.error)."""
    lines = [ln for ln in stderr.splitlines() if ":CONSOLE" in ln]
    return [ln for ln in lines if "Uncaught" in ln or ":ERROR:CONSOLE" in ln or "Error" in ln]


def _svg_group(dom, path):
    """The tree element (``<g class=...><rect id=ID ...></rect><text ...>label</text>``) of the system
    at the dotted ``path`` (N2's id: the path with '_'): returns (class, label, text is visible) or None."""
    m = re.search(r'<g class="([^"]*)"[^>]*><rect[^>]*\bid="' + re.escape(path.replace(".", "_")) +
                  r'"[^>]*></rect><text([^>]*)>([^<]*)</text>', dom)
    return (m.group(1), m.group(3), "visibility: visible" in m.group(2)) if m else None


def _trees(dom):
    """The model tree and the solver tree parts of the rendered DOM."""
    tree = dom.split('<g id="tree"', 1)[1]
    model, solver = tree.split('id="solver_tree"', 1)
    return model, solver


def _text_labels(dom):
    return re.findall(r"<text\b[^>]*>([^<]*)</text>", dom)


@pytest.fixture(scope="module")
def n2_page(tmp_path_factory):
    """The vehicle's N2 page and the paths of its systems (from the OpenMDAO model itself)."""
    from marsflap.explore.doe import vehicle_problem
    path = write_n2(tmp_path_factory.mktemp("n2") / "vehicle.html", num_nodes=1)
    prob = vehicle_problem(1, domain_check="warn")
    prob.setup()
    prob.final_setup()
    systems = [s.pathname for s in prob.model.system_iter(recurse=True) if s.pathname.startswith("vehicle")]
    return path, systems


def test_n2_page_renders_the_vehicle_and_its_newton_loop(n2_page, tmp_path):
    browser = _chromium()
    page, systems = n2_page
    dom, log = _run_browser(browser, page, tmp_path, "--dump-dom")
    assert not _console_errors(log), "console errors on the N2 page:\n" + "\n".join(_console_errors(log))
    # N2 shows its red "Show N2 Error" button (made visible by its error handler) when drawing failed
    assert not re.search(r'id="show-error-button-container"[^>]*visibility: visible', dom), "N2 Error shown"
    labels = _text_labels(dom)
    assert len(labels) > 50, f"the N2 page rendered only {len(labels)} SVG labels (it failed to draw)"
    model_tree, solver_tree = _trees(dom)
    # every group and component of the vehicle is drawn in the model tree with its name, visible
    assert {"vehicle", "vehicle.sizing", NEWTON_GROUP, "vehicle.power", "vehicle.endurance"} <= set(systems)
    for path in systems:
        el = _svg_group(model_tree, path)
        assert el is not None, f"system {path} is not drawn in the N2 model tree"
        cls, label, visible = el
        assert "model_tree_grp" in cls and label == path.rsplit(".", 1)[-1] and visible, (path, el)
    # the Newton loop's members are drawn (ids are the dotted paths with '_'): the <CL> surrogate and the
    # balance; the wing geometry and the lift follow the loop, in the sizing group
    loop_members = {p.rsplit(".", 1)[-1] for p in systems if p.startswith(NEWTON_GROUP + ".")}
    assert loop_members == {"lift_coefficient", "balance"}
    assert {"vehicle.sizing.geometry", "vehicle.sizing.lift"} <= set(systems)
    # the default (linear) solver view: the loop's DirectSolver; the other groups run once
    assert _svg_group(solver_tree, NEWTON_GROUP)[:2] == ("solver_ln_direct solver_group subsystem", "LN: Direct")
    assert _svg_group(solver_tree, "vehicle.sizing")[1] == "LN: RUNONCE"


def test_n2_nonlinear_solver_view_shows_newton_on_lift_balance(n2_page, tmp_path):
    browser = _chromium()
    page, systems = n2_page
    dom, log = _run_browser(browser, page, tmp_path, "--dump-dom", after_load=SHOW_NONLINEAR_SOLVERS)
    assert not _console_errors(log), "\n".join(_console_errors(log))
    _, solver_tree = _trees(dom)
    solvers = {p: _svg_group(solver_tree, p) for p in systems}
    assert all(solvers.values()), [p for p, el in solvers.items() if el is None]
    newton = {p: el for p, el in solvers.items() if "solver_nl_newton" in el[0]}
    # the one Newton-solved loop (solve_subsystems on), and nothing else
    assert list(newton) == [NEWTON_GROUP]
    assert newton[NEWTON_GROUP][1:] == ("NL: Newton (sub_solve)", True)
    assert solvers["vehicle.sizing"][:2] == ("solver_nl_runonce solver_group subsystem", "NL: RUNONCE")


def test_n2_screenshot(n2_page, tmp_path):
    browser = _chromium()
    page, _ = n2_page
    png = tmp_path / "n2.png"
    _, log = _run_browser(browser, page, tmp_path, "--window-size=1600,1000", f"--screenshot={png}")
    assert not _console_errors(log), "\n".join(_console_errors(log))
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert (width, height) == (1600, 1000)
    # a drawn diagram (hundreds of coloured cells and labels) compresses far worse than a page with
    # one error button: measured 131 kB drawn vs. 12 kB for the failed page (Chromium 156)
    assert len(data) > 60_000, f"screenshot is only {len(data)} bytes: the diagram was not drawn"
    import matplotlib.image as mpimg
    rgb = np.round(mpimg.imread(png)[..., :3] * 255).astype(int)
    white = np.all(rgb >= 250, axis=2).mean()
    colours = len(np.unique(rgb[..., 0] * 65536 + rgb[..., 1] * 256 + rgb[..., 2]))
    # drawn: white background around the matrix, thousands of colours (cells, boxes, anti-aliased
    # text); measured 48 % white and 5268 colours, the failed page 0 % white and 386 colours
    assert 0.2 < white < 0.8 and colours > 1000, (white, colours)
    # the loop's DirectSolver box in the solver tree: N2's colour for 'LN: Direct' (#80b1d3) at its
    # fill-opacity 0.8 over white; measured 11 312 pixels (a 54 x 214 box)
    direct = np.round(0.8 * np.array([0x80, 0xB1, 0xD3]) + 0.2 * 255)
    assert np.all(np.abs(rgb - direct) <= 3, axis=2).sum() > 2000


def test_missing_browser_skips_locally_and_fails_under_ci(monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="under CI.*apt-get install -y chromium"):
        _chromium()
    monkeypatch.delenv("CI")
    with pytest.raises(pytest.skip.Exception, match="no chromium or chromium-browser on PATH"):
        _chromium()


def test_every_marsflap_nonlinear_solver_keeps_a_name_n2_knows():
    """N2's JavaScript has a fixed table of solver names; a subclass with a new SOLVER string breaks the
    whole page (the 'reading nl' error). Every marsflap solver keeps its OpenMDAO parent's name."""
    import inspect

    from openmdao.solvers.solver import NonlinearSolver

    import marsflap.groups.hover_sizing as hs
    import marsflap.groups.mission_sizing as ms
    solvers = [c for mod in (hs, ms) for _, c in inspect.getmembers(mod, inspect.isclass)
               if issubclass(c, NonlinearSolver) and c.__module__.startswith("marsflap")]
    assert {c.__name__ for c in solvers} >= {"SizingNewtonSolver", "MissionNewtonSolver"}
    for cls in solvers:
        parent = next(b for b in cls.__mro__[1:] if b.__module__.startswith("openmdao"))
        assert cls.SOLVER == parent.SOLVER, cls.__name__
