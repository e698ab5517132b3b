"""Files of the agile_cell ROS package (pddl/, config/, scripts/), found through rospkg.

Library code never locates the repository through ``__file__``: in a devel space rospkg answers
the source tree, in an install space ``share/agile_cell``. Command-line defaults use this; every
such path can also be given as an argument. rospkg is imported on use (it needs no ROS master).
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional, Tuple

PACKAGE = "agile_cell"


class PackageNotFound(RuntimeError):
    """agile_cell is not on ROS_PACKAGE_PATH (``source setup.bash`` first), or a file is absent."""


def package_root() -> Path:
    """The package's folder as rospkg finds it."""
    import rospkg  # imported here: only command-line defaults need it

    try:
        return Path(rospkg.RosPack().get_path(PACKAGE))
    except rospkg.ResourceNotFound as error:
        raise PackageNotFound(f"ROS package {PACKAGE} not found on ROS_PACKAGE_PATH ({error}); "
                              f"source setup.bash or pass the path explicitly") from error


def package_file(*parts: str) -> str:
    """A path inside the package (not checked for existence: a default, which the user may replace)."""
    return str(package_root().joinpath(*parts))


def paper_problem_paths(domain: Optional[str], problem: Optional[str]) -> Tuple[str, str]:
    """``domain``/``problem`` as given, else the seed paper's files in the package
    (raises PackageNotFound when one is needed and agile_cell is not found)."""
    return (domain or package_file("pddl", "paper", "domain.pddl"),
            problem or package_file("pddl", "paper", "problem.pddl"))
