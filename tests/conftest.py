"""Shared helpers for the test suite: small case factories built from the data model."""

from __future__ import annotations

import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))

from factories import tang_dowell  # noqa: E402


@pytest.fixture
def td_case():
    return tang_dowell()
