"""What agile_cell needs from outside the project, read from ``config/dependencies.txt``, and the
check that proves a machine has it.

Each line of the manifest is ``kind name provider package_xml_key``: a ``python`` module that must
import, a ``command`` that must be on PATH, a ``rosnode`` (``pkg/executable``) that ``rosrun`` must
find, or a ``build`` package only the catkin build needs. ``provider`` is ``deb:NAME`` (installed
by the bootstrap with apt-get), ``pypi:NAME`` (the virtualenv) or ``project:PATH`` (a package of
this repository that the bootstrap's catkin build makes, e.g. ``msgs/osrf_gear``). The bootstrap's last step runs
``python -m agile_cell.dependencies MANIFEST`` in the nodes' python after ``source setup.bash``;
test/unit/test_dependencies.py checks that the manifest covers every import and command.

Standard library only: it runs before anything else of the project is known to work.
"""
from __future__ import annotations

import contextlib
import ctypes
import importlib
import os
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Iterator, List, Optional, Sequence

KINDS = ("python", "command", "rosnode", "build")
PROVIDERS = ("deb:", "pypi:", "project:")


@dataclass(frozen=True)
class Dependency:
    """One manifest line."""

    kind: str
    name: str
    provider: str
    package_xml_key: Optional[str]
    line: int

    @property
    def debian_package(self) -> Optional[str]:
        return self.provider[4:] if self.provider.startswith("deb:") else None

    def describe_provider(self) -> str:
        if self.provider.startswith("deb:"):
            return f"Debian package {self.provider[4:]}"
        if self.provider.startswith("project:"):
            return f"project package {self.provider[8:]} (built by the bootstrap's catkin step: make bootstrap)"
        return f"PyPI package {self.provider[5:]} (in the virtualenv)"


class ManifestError(ValueError):
    """A malformed line in the manifest."""


def read_manifest(path: Path) -> List[Dependency]:
    """The manifest's lines; a malformed one raises ManifestError naming the file and line."""
    deps: List[Dependency] = []
    for number, raw in enumerate(Path(path).read_text(encoding="utf-8").splitlines(), start=1):
        text = "" if raw.lstrip().startswith("#") else raw.strip()
        if not text:
            continue
        fields = text.split()
        if len(fields) != 4 or fields[0] not in KINDS or not fields[2].startswith(PROVIDERS):
            raise ManifestError(f"{path}:{number}: expected 'kind name deb:|pypi:|project:provider key', "
                                f"kind one of {', '.join(KINDS)}: {raw.strip()!r}")
        deps.append(Dependency(fields[0], fields[1], fields[2], None if fields[3] == "-" else fields[3],
                               number))
    return deps


@contextlib.contextmanager
def _quiet_output() -> Iterator[None]:
    """Silence file descriptors 1 and 2 (pybullet prints its build time from C on import)."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    try:
        with open(os.devnull, "w", encoding="utf-8") as devnull:
            os.dup2(devnull.fileno(), 1)
            os.dup2(devnull.fileno(), 2)
            yield
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        ctypes.CDLL(None).fflush(None)  # C stdio buffers (a pipe is fully buffered) go to /dev/null too
        for fd, copy in ((1, saved[0]), (2, saved[1])):
            os.dup2(copy, fd)
            os.close(copy)


def _prefixes() -> List[Path]:
    prefixes = [Path(p) for p in os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep) if p]
    prefixes += [Path("/usr")] + sorted(Path("/opt/ros").glob("*"))
    return prefixes


def find_ros_executable(package: str, executable: str) -> Optional[Path]:
    """Where ``rosrun package executable`` finds a compiled or installed executable, if anywhere."""
    for prefix in _prefixes():
        for candidate in (prefix / "lib" / package / executable, prefix / "libexec" / package / executable):
            if candidate.is_file() and os.access(candidate, os.X_OK):
                return candidate
    return None


def gap_of(dep: Dependency) -> Optional[str]:
    """One line saying what is missing and which package provides it, or None when present."""
    if dep.kind == "python":
        try:
            with _quiet_output():
                importlib.import_module(dep.name)
        except Exception as error:  # an import may fail with any error, not only ImportError
            return (f"missing python module {dep.name} ({type(error).__name__}: {error}); "
                    f"install the {dep.describe_provider()}")
        return None
    if dep.kind == "command":
        if shutil.which(dep.name) is None:
            return f"missing command {dep.name}; install the {dep.describe_provider()}"
        return None
    if dep.kind == "rosnode":
        package, _, executable = dep.name.partition("/")
        if find_ros_executable(package, executable) is None:
            return f"missing ROS executable {dep.name} (rosrun {package} {executable}); " \
                   f"install the {dep.describe_provider()}"
        return None
    return None  # build-only packages are proven by the catkin build itself


def gaps(deps: Iterable[Dependency]) -> List[str]:
    return [gap for gap in (gap_of(dep) for dep in deps) if gap is not None]


def main(argv: Sequence[str]) -> int:
    if len(argv) != 1:
        print("usage: python -m agile_cell.dependencies config/dependencies.txt", file=sys.stderr)
        return 2
    try:
        deps = read_manifest(Path(argv[0]))
    except (OSError, ManifestError) as error:
        print(f"[bootstrap] check: {error}", file=sys.stderr)
        return 2
    found = gaps(deps)
    for gap in found:
        print(f"[bootstrap] check: {gap}", file=sys.stderr)
    if found:
        return 1
    checked = sum(1 for dep in deps if dep.kind != "build")
    print(f"[bootstrap] check: {checked} modules and commands present")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
