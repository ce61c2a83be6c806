"""Shared test helpers: where SHOP3's conformance data lives (read in place, never copied)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
CONFORMANCE = Path(os.environ.get("PLEV_CONFORMANCE", REPO.parent / "shared" / "conformance"))


def conformance_dir() -> Path:
    if not CONFORMANCE.is_dir():
        pytest.skip(f"SHOP3 conformance data not found at {CONFORMANCE} (a user's clone has no ../shared)")
    return CONFORMANCE
