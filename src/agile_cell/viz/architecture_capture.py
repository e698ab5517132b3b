"""``draw_architecture``: run a launch file on a private ROS master, read what its nodes registered,
and write the architecture picture (agile_cell.viz.architecture) as SVG.

``draw_architecture [--launch launch/demo.launch] [--out docs/architecture.svg] [--dot FILE]
[--timeout-s 120] [name:=value ...]`` starts ``roscore`` on a free port (so it never meets another
run's nodes), then ``roslaunch`` with its logs and outputs in a scratch folder, waits until every
node roslaunch's own loader says the file starts is registered and the registrations have settled,
reads the master's system state and the nodes' parameters, stops both and renders with graphviz
``dot``. The trial starts too (the demo supervisor starts it), but only the registrations are read,
so a run lasts the nodes' start-up.
"""
from __future__ import annotations

import argparse
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ElementTree
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

from agile_cell.viz.architecture import LaunchedNode, SystemState, build_graph, node_module, to_dot
from agile_cell.viz.errors import VizError

REPO = Path(__file__).resolve().parents[3]
POLL_S = 0.5
#: wall s the registrations must stay unchanged: nodes register most of their topics in setup(),
#: after waiting for their peers, so "every node is there" is not yet the whole graph
SETTLE_S = 8.0


def launched_nodes(launch_path: Path, args: Sequence[str] = ()) -> Tuple[LaunchedNode, ...]:
    """The nodes ``launch_path`` starts (includes, args, if/unless resolved), by roslaunch's own
    loader: no master needed. ``args``: ``name:=value`` as on roslaunch's command line."""
    import roslaunch.config
    import rosgraph.names

    config = roslaunch.config.load_config_default([(str(launch_path), list(args))], None, verbose=False)
    return tuple(LaunchedNode(rosgraph.names.ns_join(node.namespace, node.name), node.package, node.type)
                 for node in config.nodes)


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _stop(process: subprocess.Popen, timeout_s: float = 30.0) -> None:
    if process.poll() is not None:
        return
    os.killpg(process.pid, signal.SIGINT)
    try:
        process.wait(timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout_s)


def _private_params(master: object, names: Sequence[str]) -> Dict[str, Mapping[str, object]]:
    everything = master.getParam("/")  # type: ignore[attr-defined]
    found: Dict[str, Mapping[str, object]] = {}
    for name in names:
        value: object = everything
        for part in name.strip("/").split("/"):
            value = value.get(part, {}) if isinstance(value, dict) else {}
        found[name] = {k: v for k, v in value.items() if not isinstance(v, dict)} if isinstance(value, dict) else {}
    return found


def capture(launch_path: Path, launch_args: Sequence[str], timeout_s: float
            ) -> Tuple[Tuple[LaunchedNode, ...], SystemState, Dict[str, Mapping[str, object]]]:
    """Run ``launch_path`` on a private master until its nodes are registered; what they registered."""
    import rosgraph

    nodes = launched_nodes(launch_path, launch_args)
    scratch = Path(tempfile.mkdtemp(prefix="agile_cell_architecture_"))
    uri = f"http://127.0.0.1:{_free_port()}"
    # ROS_HOME stays: the population's kinematics facts are cached there (as for make demo)
    env = dict(os.environ, ROS_MASTER_URI=uri, ROS_LOG_DIR=str(scratch / "log"))
    log = open(scratch / "roslaunch.log", "w")
    core = subprocess.Popen(["roscore", "-p", uri.rsplit(":", 1)[1]], env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    launch: Optional[subprocess.Popen] = None
    try:
        master = rosgraph.Master("/draw_architecture", master_uri=uri)
        deadline = time.monotonic() + timeout_s
        while not _answers(master):
            _check(deadline, core, "roscore", scratch)
        # the demo's outputs (score.log, kpi.json, ...) go to the scratch folder, not the user's
        outputs = [f"output_dir:={scratch / 'out'}"] if "output_dir" in _declared_args(launch_path) else []
        launch = subprocess.Popen(["roslaunch", str(launch_path), *launch_args, *outputs],
                                  env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        wanted = {n.name for n in nodes}
        while not wanted <= SystemState.from_master(master.getSystemState()).nodes():
            _check(deadline, launch, "roslaunch", scratch)
        state = SystemState.from_master(master.getSystemState())
        settled = time.monotonic()
        while time.monotonic() - settled < SETTLE_S:
            _check(deadline, launch, "roslaunch", scratch)
            latest = SystemState.from_master(master.getSystemState())
            if latest != state:
                state, settled = latest, time.monotonic()
        params = _private_params(master, sorted(wanted))
    finally:
        if launch is not None:
            _stop(launch)
        _stop(core)
        log.close()
    shutil.rmtree(scratch, ignore_errors=True)  # kept, with its log, only when the capture failed
    return nodes, state, params


def _declared_args(launch_path: Path) -> List[str]:
    return [arg.get("name", "") for arg in ElementTree.parse(launch_path).getroot().iter("arg")]


def _answers(master: object) -> bool:
    try:
        master.getPid()  # type: ignore[attr-defined]
        return True
    except OSError:
        return False


def _check(deadline: float, process: subprocess.Popen, what: str, scratch: Path) -> None:
    if process.poll() is not None:
        raise VizError(f"{what} ended (exit status {process.returncode}); see {scratch / 'roslaunch.log'}")
    if time.monotonic() > deadline:
        raise VizError(f"the launch's nodes were not all registered in time; see {scratch / 'roslaunch.log'}")
    time.sleep(POLL_S)


def render_svg(dot_text: str, out_svg: Path) -> None:
    """``dot -Tsvg`` of ``dot_text`` into ``out_svg``."""
    done = subprocess.run(["dot", "-Tsvg", "-o", str(out_svg)], input=dot_text.encode("utf-8"),
                          capture_output=True, timeout=60, check=False)
    if done.returncode != 0:
        raise VizError(f"dot failed: {done.stderr.decode('utf-8', 'replace').strip()[:300]}")


def parse_options(argv: Sequence[str]) -> argparse.Namespace:
    """The command line; ``name:=value`` words are the launch file's args (ROS's ``__x:=`` dropped)."""
    parser = argparse.ArgumentParser(prog="draw_architecture",
                                     description="Draw docs/architecture.svg from a running launch file.")
    parser.add_argument("--launch", type=Path, default=REPO / "launch" / "demo.launch")
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "architecture.svg")
    parser.add_argument("--dot", type=Path, help="also write the DOT text here")
    parser.add_argument("--timeout-s", type=float, default=120.0, help="wall s for the nodes to register")
    parser.add_argument("launch_args", nargs="*", help="name:=value arguments of the launch file")
    return parser.parse_args([word for word in argv if not word.startswith("__")])


def main(argv: Optional[List[str]] = None) -> int:
    options = parse_options(sys.argv[1:] if argv is None else argv)
    try:
        nodes, state, params = capture(options.launch, options.launch_args, options.timeout_s)
        modules = {n.name: node_module(REPO / "scripts", n.executable) if n.package == "agile_cell" else ""
                   for n in nodes}
        dot_text = to_dot(build_graph(nodes, modules, state, params),
                          title=f"roslaunch agile_cell {options.launch.name}: nodes, topics, services")
        if options.dot:
            options.dot.write_text(dot_text, encoding="utf-8")
        render_svg(dot_text, options.out)
    except VizError as error:
        print(f"draw_architecture: {error}", file=sys.stderr)
        return 1
    print(f"wrote {options.out} ({len(nodes)} nodes)")
    return 0
