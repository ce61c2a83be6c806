"""Shared test helpers: where SHOP3's conformance data lives (read in place, never copied)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from wheel_venv import build_wheel, copy_checkout, make_venv

REPO = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("PLEV_SHARED", REPO.parent / "shared"))  # ../shared beside the checkout
CONFORMANCE = Path(os.environ.get("PLEV_CONFORMANCE", SHARED / "conformance"))


@pytest.fixture(scope="session", autouse=True)
def no_terminal_size():
    """Output as a pipe gets it (120 columns), whoever runs the tests: pytest-xdist's workers inherit
    COLUMNS=80 and LINES=24 from execnet, which the tables would honour."""
    with pytest.MonkeyPatch.context() as patch:
        patch.delenv("COLUMNS", raising=False)
        patch.delenv("LINES", raising=False)
        yield


@pytest.fixture(scope="session", autouse=True)
def session_store(tmp_path_factory: pytest.TempPathFactory):
    """A default TXX store for what runs outside a test function (module-scoped fixtures evaluate
    before ``private_store`` is set up): never the user's store, and no test writes to it."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("PLEV_STORE", str(tmp_path_factory.mktemp("plev-session-store") / "experience.sqlite"))
        yield


@pytest.fixture(autouse=True)
def private_store(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Every test (and every process it starts) gets its own default TXX store, never the user's."""
    store = tmp_path_factory.mktemp("plev-store") / "experience.sqlite"
    monkeypatch.setenv("PLEV_STORE", str(store))
    return store


def conformance_dir() -> Path:
    if not CONFORMANCE.is_dir():
        pytest.skip(f"SHOP3 conformance data not found at {CONFORMANCE} (a user's clone has no ../shared)")
    return CONFORMANCE


# The installed product (wheel_venv.py), built once per session: test_wheel.py and test_new_user.py share it.
@pytest.fixture(scope="session")
def source(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A copy of the checkout to build from, so no build/ or egg-info is left in the repository."""
    return copy_checkout(tmp_path_factory.mktemp("src"))


@pytest.fixture(scope="session")
def wheel(source: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return build_wheel(source, tmp_path_factory.mktemp("dist"))


@pytest.fixture(scope="session")
def venv(wheel: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A fresh venv with the wheel and the extras ``sim`` and ``plots``."""
    return make_venv(wheel, "[sim,plots]", tmp_path_factory.mktemp("venv"))


@pytest.fixture(scope="session")
def bare_venv(wheel: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The wheel without extras: no pybullet, no matplotlib."""
    return make_venv(wheel, "", tmp_path_factory.mktemp("bare-venv"))
