"""The project's own promises: CI runs the README's test command exactly."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```bash\n(.*?)```", readme.split("## Quick start")[1].split("\n## ")[0], re.S)
    assert len(blocks) == 2, "the quick start has two commands"
    test_command = blocks[1].strip()
    assert "pytest" in test_command
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert test_command in ci


def test_import_is_lazy():
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", "import sys, flexwing; print('scipy' in sys.modules, 'matplotlib' in sys.modules)"],
                         capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_a_static_command_loads_only_what_it_uses(tmp_path):
    """``flexwing static`` (a one-shot command, the numpy kernels) loads neither numba, the file
    and plot libraries nor the time integrator: the whole process stays short."""
    import subprocess
    import sys

    code = ("import sys; from flexwing.cli import main; code = main(['static', 'tang_dowell_store']); "
            "print(*[m in sys.modules for m in ('numba', 'xarray', 'pandas', 'matplotlib', "
            "'flexwing.solvers.integrator')])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=tmp_path)
    assert out.stdout.split()[-5:] == ["False"] * 5, out.stdout


def test_ci_runs_the_slow_tier_in_a_step_of_its_own():
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert "python -m pytest -q -m slow" in ci
    import tomllib

    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    addopts = pyproject["tool"]["pytest"]["ini_options"]["addopts"]
    assert "-m 'not slow'" in addopts  # the default tier leaves the slow runs out


def test_the_tests_run_on_every_core_with_the_plugin_the_test_extra_installs():
    import tomllib

    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "-n auto" in pyproject["tool"]["pytest"]["ini_options"]["addopts"]
    assert any(r.startswith("pytest-xdist") for r in pyproject["project"]["optional-dependencies"]["test"])
