"""control never imports OMPL, and the run-primitive CLI module imports without the heavy
stack (its parser needs the primitives' registry, which loads pinocchio, but not MuJoCo)."""

from __future__ import annotations

import subprocess
import sys


def _modules_after(code: str) -> set[str]:
    out = subprocess.run(
        [sys.executable, "-c", code + "\nimport sys\nprint('\\n'.join(sys.modules))"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return set(out.split())


def test_control_never_imports_ompl():
    mods = _modules_after("import loco.runner, control.primitives, control.controllers")
    assert not {m for m in mods if m == "ompl" or m.startswith(("ompl.", "mp_ompl.ompl"))}


def test_cli_module_does_not_load_pinocchio_or_mujoco():
    mods = _modules_after("import loco.cli.run_primitive")
    assert "pinocchio" not in mods and "mujoco" not in mods
