"""The installed product, built once per test session (per xdist worker): a copy of the checkout, the
wheel built from it, and fresh venvs outside the checkout with the wheel installed at the versions of
constraints.txt.  test_wheel.py and test_new_user.py share them (conftest.py's session fixtures; both
modules are in the xdist group ``wheel``, so one worker builds and installs once)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
NOT_SHIPPED = (".venv", ".git", "build", "dist", "*.egg-info", "__pycache__", ".pytest_cache", "out")


def run(args: list[str], cwd: Path, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)


def clean_env() -> dict:
    """The environment of a new user: no plev variable, no PYTHONPATH pointing into the checkout, and no
    PYTHONDONTWRITEBYTECODE (this machine sets it): the venvs are installed without bytecode, so Python
    caches each module's at its first import, as for any user, instead of compiling it in every process."""
    dropped = ("PYTHONPATH", "PYTHONDONTWRITEBYTECODE")
    return {k: v for k, v in os.environ.items() if not k.startswith("PLEV_") and k not in dropped}


def copy_checkout(into: Path) -> Path:
    """A copy of the checkout to build from, so no build/ or egg-info is left in the repository."""
    copy = into / "plev"
    shutil.copytree(REPO, copy, ignore=shutil.ignore_patterns(*NOT_SHIPPED))
    return copy


def build_wheel(source: Path, dist: Path) -> Path:
    built = run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(dist), str(source)], source)
    assert built.returncode == 0, built.stderr
    (found,) = dist.glob("plev-*.whl")
    return found


def make_venv(wheel: Path, extras: str, root: Path) -> Path:
    """A fresh venv at ``root`` with the wheel and ``extras`` (``[sim,plots]`` or ``""``) installed.  Without
    compiling every module of numpy, matplotlib and pybullet to bytecode first (pip's default, 18 of its 30 s of
    CPU here): Python compiles what a command imports when it first imports it, as from any source install."""
    made = run([sys.executable, "-m", "venv", "--without-pip", str(root)], root)
    assert made.returncode == 0, made.stderr
    python = root / "bin" / "python"
    installed = run([sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet", "--no-compile",
                     "-c", str(REPO / "constraints.txt"), f"{wheel}{extras}"], root, clean_env())
    assert installed.returncode == 0, installed.stderr
    return root
