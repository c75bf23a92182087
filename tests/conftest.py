"""Shared fixtures: paths to test data and the paper's operating conditions."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data"

#: Niu, Cao & Xiong (2017), Table 2: (axial load [N], radial load [N], free contact angle [deg]),
#: all at 5000 rpm with the outer ring fixed.
NIU_CONDITIONS = {1: (1000.0, 0.0, 20.0), 2: (2000.0, 0.0, 20.0), 3: (0.0, 1000.0, 0.0),
                  4: (1000.0, 2000.0, 20.0)}
NIU_SPEED_RPM = 5000.0


def read_reference(name: str) -> list[dict[str, str]]:
    """Rows of a CSV in tests/data, skipping '#' comment lines."""
    with (DATA / name).open() as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


@pytest.fixture(scope="session")
def niu_contact_rows() -> list[dict[str, str]]:
    """Tables 4 and 6 of the paper."""
    return read_reference("niu2017_contact.csv")
