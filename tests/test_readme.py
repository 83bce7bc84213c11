"""The README's problem script runs as written (in a temporary directory)."""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_problem_script_runs(capsys):
    text = README.read_text()
    block = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    block = block.replace("om.Problem()", "om.Problem(reports=False)")
    exec(compile(block, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "35.8" in out
    assert Path("n2.html").exists()


def test_readme_starts_with_the_two_commands():
    text = README.read_text()
    first_block = re.search(r"```bash\n(.*?)```", text, re.S).group(1)
    commands = [line.split("#")[0].strip() for line in first_block.splitlines() if line.strip()]
    assert commands == ["make size", "make test"]


def test_readme_power_model_snippet_runs_and_prints_what_it_says(capsys):
    text = README.read_text()
    block = next(b for b in re.findall(r"```python\n(.*?)```", text, re.S) if 'power_model="eq16-18"' in b)
    exec(compile(block, "README.md", "exec"), {})
    numbers = [float(x) for x in re.findall(r"[-+]?\d+\.\d+(?:e[-+]?\d+)?", capsys.readouterr().out)]
    claimed = [float(x) for x in re.search(r"about ([\d.]+) and ([\d.]+)", block).groups()]
    assert len(numbers) == 2
    assert [round(n, 2) for n in numbers] == claimed


def test_openmdao_check_all_on_the_readme_script_passes(tmp_path):
    """``openmdao check -c all`` on the README's problem script, as a user runs it.  It used to end in
    a traceback: the sparsity check steps efficiency = 1 (the default) just above its inclusive bound.

    The sparsity check compares the declared partials with finite differences at the values before
    the run (the aerodynamic moment series are still zero there, so every aerodynamic term and its
    derivatives vanish).  A partial declared but zero at that point is reported, and is not an error:
    the declared pattern is the structural one (nonzero at converged designs).  A partial computed
    nonzero but not declared ('C' in OpenMDAO's pattern) would be one, and there is none."""
    import os
    import subprocess
    import sys
    script = tmp_path / "readme_script.py"
    script.write_text(re.search(r"```python\n(.*?)```", README.read_text(), re.S).group(1))
    src = Path(__file__).resolve().parents[1] / "src"
    env = dict(os.environ, OPENMDAO_REPORTS="0",
               PYTHONPATH=os.pathsep.join([str(src), os.environ.get("PYTHONPATH", "")]))
    cmd = [sys.executable, "-c", "import sys\nfrom openmdao.utils.om import openmdao_cmd\n"
           "sys.argv = ['openmdao'] + sys.argv[1:]\nopenmdao_cmd()\n", "check", "-c", "all", str(script)]
    proc = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, env=env, timeout=600)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-3000:]
    assert "Traceback" not in out and "Error" not in out, out[-3000:]
    assert "sparsity check complete" in out
    patterns = re.findall(r"\(C\)omputed sparsity pattern for sub-jacobian [^\n]*:\n((?:[.DCx]+ +\d+\n)+)", out)
    undeclared = [p for p in patterns if "C" in p]
    assert not undeclared, undeclared
