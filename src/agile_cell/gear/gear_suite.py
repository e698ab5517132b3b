"""``scripts/run_gear_suite GEAR_CHECKOUT``: GEAR 2.1.7's own test suite, ``test_ariac``, run
against this project's cell through ``osrf_gear``'s ``gear.py``.

It lays GEAR's ``ariac_example`` and ``test_ariac`` packages out in a scratch catkin workspace
outside the repository (:mod:`.gear_suite_layout` says how and which files change), overlaid on
this project's workspace; installs the Debian packages GEAR's scripts import; builds (GEAR's C++
``ariac_example_node`` too when the ``osrf_gear`` C++ headers are there); runs each rostest of
test_ariac's CMakeLists.txt as ``rostest test_ariac NAME.test``, one after the other; and prints
one row per test: pass or fail, and the first line that says why.

No rospy: it drives ``catkin_make``, ``apt-get`` and ``rostest`` as programs.
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

from agile_cell.gear import gear_suite_layout as layout

CPP_EXAMPLE_TIMEOUT_S = 120.0  # wall s for GEAR's C++ example node to start a competition and get its order
CPP_EXAMPLE_MARKERS = ("Competition started!", "Received order:")
CPP_EXAMPLE_NAME = "ariac_example_node (C++)"
TEST_TIMEOUT_S = 900.0        # beyond every time-limit of GEAR's .test files: a hung rostest
FAILURE_WIDTH = 110           # characters of the failure column
EXIT_BAD_CHECKOUT = 2
EXIT_FAILURES = 1

SIMULATOR_ERROR = "gear.py: error:"
_SECTION_RE = re.compile(r"^\[.*\]\[(FAILURE|ERROR)\]-*\s*$")
_ANSI_RE = re.compile(r"\x1b\[[0-9;]*m")          # rostest colours its summary, into a pipe too
_RESULT_RE = re.compile(r"^\s*\*\s*RESULT:\s*(\w+)")
_NOISE = ("File \"", "Traceback", "----", "[ROSUNIT]", "[Testcase")


@dataclass(frozen=True)
class TestResult:
    """One rostest's outcome."""

    name: str
    passed: bool
    reason: str = ""


def first_failure_line(output: str) -> str:
    """The first line of rostest's output that says why a test failed ('' if none does).

    rostest's summary gives each failed test a ``[...][FAILURE]----`` section whose first line
    is the assertion's message; a launch that never got as far has an ``ERROR``/``RLException``
    line instead. A configuration gear.py refused is the first failure of all."""
    lines = _ANSI_RE.sub("", output).splitlines()
    for line in lines:                  # the simulator refused its configuration: that comes first
        if line.startswith(SIMULATOR_ERROR):
            return line.strip()
    for index, line in enumerate(lines):
        if _SECTION_RE.match(line):
            for text in lines[index + 1:]:
                if text.strip() and not text.strip().startswith(_NOISE):
                    return text.strip()
    for line in lines:
        stripped = line.strip()
        if stripped.startswith(("FAILURE:", "ERROR:", "RLException:", "[ERROR]")) or "Exception:" in stripped:
            return stripped
    return ""


def test_passed(returncode: int, output: str) -> bool:
    """rostest's exit code 0 and its summary's ``RESULT: SUCCESS``."""
    results = [match.group(1) for match in map(_RESULT_RE.match, _ANSI_RE.sub("", output).splitlines()) if match]
    return returncode == 0 and results[-1:] == ["SUCCESS"]


def format_table(results: Sequence[TestResult]) -> str:
    """The pass/fail table, and a last line counting the passes."""
    width = max([len("test")] + [len(result.name) for result in results])
    rows = [f"{'test':<{width}}  result  first failure line", f"{'-' * width}  ------  {'-' * 18}"]
    for result in results:
        reason = result.reason if len(result.reason) <= FAILURE_WIDTH else result.reason[:FAILURE_WIDTH - 3] + "..."
        verdict, why = ("pass", "") if result.passed else ("FAIL", reason)
        rows.append(f"{result.name:<{width}}  {verdict:<6}  {why}".rstrip())
    rows.append(f"{sum(result.passed for result in results)} of {len(results)} passed")
    return "\n".join(rows)


def lay_out(checkout: Path, src: Path) -> Tuple[List[str], List[str]]:
    """Copy GEAR's two packages from ``checkout`` into the workspace's ``src`` (replacing an
    earlier copy); the rostests to run and one note per changed file."""
    notes: List[str] = []
    example = src / layout.EXAMPLE_PACKAGE
    shutil.rmtree(example, ignore_errors=True)
    shutil.copytree(checkout / layout.EXAMPLE_PACKAGE, example)
    for path in sorted(example.rglob("*")):
        if path.is_file() and path.suffix in ("", ".py"):
            notes += _fix_python(path, path.relative_to(src))
        elif path.suffix == ".cpp":
            fixed, fixes = layout.cpp_fixes(path.read_text(encoding="utf-8"))
            path.write_text(fixed, encoding="utf-8")
            notes += [f"{path.relative_to(src)}: {fix}" for fix in fixes]
    source = checkout / layout.TEST_PACKAGE
    cmake_text = (source / "CMakeLists.txt").read_text(encoding="utf-8")
    package = src / layout.TEST_PACKAGE
    shutil.rmtree(package, ignore_errors=True)
    package.mkdir(parents=True)
    for name in ("package.xml", "CMakeLists.txt"):
        shutil.copy2(source / name, package / name)
    config_dir = str((checkout / "osrf_gear" / "config").resolve())
    for placement in layout.install_layout(cmake_text):
        target = package / placement.target
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(source / placement.source, target)
        if placement.executable:
            target.chmod(0o755)
        relative = target.relative_to(src)
        if target.suffix == ".test":
            text, count = layout.point_config_at_checkout(target.read_text(encoding="utf-8"), config_dir)
            if count:
                target.write_text(text, encoding="utf-8")
                notes.append(f"{relative}: $(find osrf_gear)/config/ -> the checkout's osrf_gear/config/")
        elif placement.executable or target.suffix == ".py":
            notes += _fix_python(target, relative)
    return [layout.test_name(test) for test in layout.rostests(cmake_text)], notes


def summarize(notes: Sequence[str]) -> List[str]:
    """One line per kind of change: ``N files: change`` when several files had the same one."""
    by_change: Dict[str, List[str]] = {}
    for note in notes:
        path, _, change = note.partition(": ")
        by_change.setdefault(change, []).append(path)
    return [f"{paths[0]}: {change}" if len(paths) == 1 else f"{len(paths)} files ({paths[0]}, ...): {change}"
            for change, paths in by_change.items()]


def _fix_python(path: Path, relative: Path) -> List[str]:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        return []
    if not layout.is_python(path.name, text):
        return []
    fixed, fixes = layout.python3_fixes(text)
    if fixed != text:
        path.write_text(fixed, encoding="utf-8")
    return [f"{relative}: {fix}" for fix in fixes]


def gear_imports(src: Path) -> List[str]:
    """The modules the Python files of the laid-out packages import."""
    texts = []
    for package in (layout.EXAMPLE_PACKAGE, layout.TEST_PACKAGE):
        for path in sorted((src / package).rglob("*")):
            if path.is_file():
                try:
                    text = path.read_text(encoding="utf-8")
                except UnicodeDecodeError:
                    continue
                if layout.is_python(path.name, text):
                    texts.append(text)
    return layout.imported_modules(texts)


def missing_debian_packages(packages: Sequence[str]) -> List[str]:
    """Those of ``packages`` dpkg does not list as installed."""
    missing = []
    for package in packages:
        status = subprocess.run(["dpkg-query", "-W", "-f=${Status}", package], capture_output=True, text=True)
        if "install ok installed" not in status.stdout:
            missing.append(package)
    return missing


def install_debian_packages(packages: Sequence[str]) -> None:
    """``apt-get install`` the missing ones (as root, or through sudo)."""
    missing = missing_debian_packages(packages)
    if not missing:
        print(f"[gear_suite] Debian packages GEAR's tests import: all present ({', '.join(packages)})")
        return
    print(f"[gear_suite] installing Debian packages: {' '.join(missing)}", flush=True)
    sudo = [] if os.geteuid() == 0 else ["sudo"]
    subprocess.run(sudo + ["apt-get", "update", "-q"], check=True, stdout=subprocess.DEVNULL)
    subprocess.run(sudo + ["apt-get", "install", "-y", "-q", "--no-install-recommends", *missing], check=True,
                   env=dict(os.environ, DEBIAN_FRONTEND="noninteractive"))


def osrf_gear_headers(env: Dict[str, str]) -> Optional[Path]:
    """The folder of the ``osrf_gear`` C++ message headers in the underlay, if it has them."""
    for prefix in env.get("CMAKE_PREFIX_PATH", "").split(":"):
        header = Path(prefix) / "include" / "osrf_gear" / "Order.h"
        if prefix and header.is_file():
            return header.parent
    return None


def build(workspace: Path, python: str, with_cpp: bool) -> bool:
    """catkin_make the scratch workspace (configure only without the C++ node); True if it built."""
    command = ["catkin_make", "-C", str(workspace), f"-DPYTHON_EXECUTABLE={python}", "-DCMAKE_BUILD_TYPE=Release"]
    if not with_cpp:
        command.append("cmake_check_build_system")       # devel space and python relays, no compiling
    log = workspace / "build.log"
    with open(log, "w", encoding="utf-8") as stream:
        done = subprocess.run(command, cwd=workspace, stdout=stream, stderr=subprocess.STDOUT)
    if done.returncode != 0:
        print(f"[gear_suite] catkin_make failed (exit {done.returncode}); the end of {log}:")
        print("\n".join(log.read_text(encoding="utf-8", errors="replace").splitlines()[-30:]))
    return done.returncode == 0


def sourced_env(setup_bash: Path) -> Dict[str, str]:
    """The environment after ``source setup_bash`` in bash (on top of this one)."""
    done = subprocess.run(["bash", "-c", 'source "$1" > /dev/null 2>&1 && env -0', "bash", str(setup_bash)],
                          capture_output=True, check=True)
    return dict(entry.split("=", 1) for entry in done.stdout.decode().split("\0") if "=" in entry)


def run_rostest(name: str, env: Dict[str, str], log_dir: Path) -> TestResult:
    """``rostest test_ariac NAME``; its output kept in ``log_dir/NAME.log``."""
    try:
        done = subprocess.run(["rostest", layout.TEST_PACKAGE, name], env=env, capture_output=True,
                              text=True, errors="replace", timeout=TEST_TIMEOUT_S)
        output, returncode = done.stdout + done.stderr, done.returncode
    except subprocess.TimeoutExpired as expired:
        output = f"{expired.stdout or ''}\nrostest did not end within {TEST_TIMEOUT_S:g} s"
        returncode = -1
    (log_dir / (name + ".log")).write_text(output, encoding="utf-8")
    passed = test_passed(returncode, output)
    reason = "" if passed else (first_failure_line(output) or f"rostest exit code {returncode}")
    return TestResult(name, passed, reason)


def cpp_example_launch(config_dir: Path) -> str:
    """A launch file of this runner's own: the cell on GEAR's sample.yaml (competition mode, as a
    team runs it) and GEAR's C++ ariac_example_node, which starts the competition and prints
    the order it receives."""
    return f"""<launch>
  <node name="ariac_sim" pkg="osrf_gear" type="gear.py" args="-f {config_dir}/sample.yaml --no-gui"/>
  <node name="ariac_example_node" pkg="ariac_example" type="ariac_example_node" output="screen"/>
</launch>
"""


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("localhost", 0))
        return probe.getsockname()[1]


def run_cpp_example(config_dir: Path, env: Dict[str, str], workspace: Path) -> TestResult:
    """GEAR's C++ example node against the cell, on a master of its own: it passes when the node
    prints that the competition started and the order it received."""
    launch = workspace / "cpp_example.launch"
    launch.write_text(cpp_example_launch(config_dir), encoding="utf-8")
    port = _free_port()
    env = dict(env, ROS_MASTER_URI=f"http://localhost:{port}")
    process = subprocess.Popen(["roslaunch", "-p", str(port), str(launch)], env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, errors="replace")
    seen: List[str] = []
    done = threading.Event()

    def read() -> None:
        for line in process.stdout:
            seen.append(line)
            if all(any(marker in text for text in seen) for marker in CPP_EXAMPLE_MARKERS):
                done.set()
        done.set()

    threading.Thread(target=read, daemon=True).start()
    done.wait(CPP_EXAMPLE_TIMEOUT_S)
    process.send_signal(signal.SIGINT)
    try:
        process.wait(30.0)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
    output = "".join(seen)
    (workspace / "logs" / "cpp_example.log").write_text(output, encoding="utf-8")
    missing = [marker for marker in CPP_EXAMPLE_MARKERS if marker not in output]
    reason = f"no '{missing[0]}' within {CPP_EXAMPLE_TIMEOUT_S:g} s" if missing else ""
    return TestResult(CPP_EXAMPLE_NAME, not missing, reason)


def default_workspace() -> Path:
    """``$XDG_CACHE_HOME/agile_cell/gear_suite-<this checkout's workspace id>``."""
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    underlay = os.environ.get("AGILE_CELL_WS", "")
    suffix = Path(underlay).name.replace("ws-", "") if underlay else "default"
    return cache / "agile_cell" / f"gear_suite-{suffix}"


def main(argv: Optional[Sequence[str]] = None) -> int:
    """The suite: lay out, install, build, run, print; exit 0 when every test passed."""
    parser = argparse.ArgumentParser(prog="run_gear_suite", description=__doc__.split("\n\n")[0])
    parser.add_argument("checkout", type=Path, help="a GEAR 2.1.7 checkout (osrf_gear/, test_ariac/, ariac_example/)")
    parser.add_argument("--workspace", type=Path, default=default_workspace(), help="the scratch catkin workspace")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="run only these tests (NAME.test)")
    args = parser.parse_args(argv)
    checkout = args.checkout.resolve()
    for package in (layout.TEST_PACKAGE, layout.EXAMPLE_PACKAGE, "osrf_gear/config"):
        if not (checkout / package).is_dir():
            print(f"run_gear_suite: {checkout} is not a GEAR checkout: no {package}/", file=sys.stderr)
            return EXIT_BAD_CHECKOUT
    src = args.workspace / "src"
    src.mkdir(parents=True, exist_ok=True)
    tests, notes = lay_out(checkout, src)
    cmake = checkout / layout.TEST_PACKAGE / "CMakeLists.txt"
    print(f"[gear_suite] {len(tests)} rostests of {cmake}, laid out in {src}")
    for note in summarize(notes):
        print(f"[gear_suite] changed {note}")
    install_debian_packages(layout.debian_packages(gear_imports(src)))
    headers = osrf_gear_headers(dict(os.environ))
    if headers is None:
        print("[gear_suite] no osrf_gear C++ headers in the underlay: GEAR's C++ ariac_example_node is not built")
    python = os.path.join(os.environ.get("VIRTUAL_ENV", "/usr"), "bin", "python3")
    if not build(args.workspace, python, with_cpp=headers is not None):
        return EXIT_FAILURES
    if headers is not None:
        print(f"[gear_suite] built GEAR's C++ ariac_example_node against {headers}")
    env = sourced_env(args.workspace / "devel" / "setup.bash")
    log_dir = args.workspace / "logs"
    log_dir.mkdir(exist_ok=True)
    chosen = [test for test in tests if not args.only or test in args.only]
    results = []
    for name in chosen:
        print(f"[gear_suite] rostest {layout.TEST_PACKAGE} {name} ...", flush=True)
        results.append(run_rostest(name, env, log_dir))
        print(f"[gear_suite]   {'pass' if results[-1].passed else 'FAIL: ' + results[-1].reason}", flush=True)
    if headers is not None and not args.only:
        print(f"[gear_suite] {CPP_EXAMPLE_NAME} ...", flush=True)
        results.append(run_cpp_example(checkout / "osrf_gear" / "config", env, args.workspace))
    print(format_table(results))
    print(f"[gear_suite] each test's output: {log_dir}/NAME.log")
    return 0 if all(result.passed for result in results) else EXIT_FAILURES


if __name__ == "__main__":
    sys.exit(main())
