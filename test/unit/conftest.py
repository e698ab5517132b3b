"""Shared pytest set-up for the unit tests (no ROS master).

- ``@pytest.mark.requires("lpg")``: the test needs a program the bootstrap installs; when it is
  missing the test FAILS naming the package (config/dependencies.txt), it is never skipped:
  a machine without it is a broken set-up, not a reason to test less.
- ``ipc_root``: the six IPC temporal domains, third-party data read in place from the checkout's
  ``../shared/data/ipc`` (or ``$AGILE_CELL_IPC_DATA``), never copied into the project. When the
  variable is set the data is expected and its absence fails; otherwise an absent folder skips
  with a message saying where it was looked for.
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from agile_cell.dependencies import read_manifest

REPO = Path(__file__).resolve().parents[2]
MANIFEST = REPO / "config" / "dependencies.txt"


def pytest_configure(config) -> None:
    config.addinivalue_line("markers", "requires(program): the test needs this program on PATH")


def pytest_runtest_setup(item) -> None:
    for marker in item.iter_markers(name="requires"):
        for program in marker.args:
            if shutil.which(program) is None:
                providers = [d.describe_provider() for d in read_manifest(MANIFEST) if d.name == program]
                hint = providers[0] if providers else "a package not in config/dependencies.txt"
                pytest.fail(f"{program} is not on PATH: install the {hint} (make bootstrap does)",
                            pytrace=False)


def ipc_data_dir() -> tuple:
    """(folder, expected): where the IPC data is and whether its absence is a failure."""
    configured = os.environ.get("AGILE_CELL_IPC_DATA")
    if configured:
        return Path(configured), True
    return (REPO.parent / "shared" / "data" / "ipc").resolve(), False


@pytest.fixture(scope="session")
def ipc_root() -> Path:
    folder, expected = ipc_data_dir()
    if not (folder / "INDEX.md").is_file() and not any(folder.glob("*/domain.pddl")):
        message = (f"IPC data not found at {folder} (the checkout's ../shared/data/ipc, or "
                   f"$AGILE_CELL_IPC_DATA)")
        if expected:
            pytest.fail(message + "; AGILE_CELL_IPC_DATA is set, so it was expected", pytrace=False)
        pytest.skip(message)
    return folder
