"""The architecture picture: docs/architecture.svg names every node demo.launch starts (so a node
added without drawing the picture again fails here), and the graph logic keeps what a reader needs.

The launch files are read by roslaunch's own loader, without a master.
"""
from __future__ import annotations

import html
import re
import subprocess
from pathlib import Path

from agile_cell.viz.architecture import (NOISE_TOPICS, LaunchedNode, SystemState, build_graph, cluster_of,
                                         collapse, node_module, to_dot)
from agile_cell.viz.architecture_capture import launched_nodes, parse_options

REPO = Path(__file__).resolve().parents[2]
SVG = REPO / "docs" / "architecture.svg"


def _svg_titles() -> set:
    return {html.unescape(t) for t in re.findall(r"<title>([^<]*)</title>", SVG.read_text(encoding="utf-8"))}


def test_the_picture_names_every_node_of_the_demo():
    nodes = [n for n in launched_nodes(REPO / "launch" / "demo.launch") if n.name != "/rosout"]
    assert len(nodes) >= 10
    svg = html.unescape(SVG.read_text(encoding="utf-8"))
    missing = [n.name for n in nodes if n.name not in _svg_titles()]
    assert not missing, f"docs/architecture.svg lacks {missing}: run rosrun agile_cell draw_architecture"
    unlabelled = [n.name for n in nodes if f"{n.package}/{n.executable}" not in svg]
    assert not unlabelled, f"docs/architecture.svg does not say which package runs {unlabelled}"


def test_the_picture_draws_no_node_the_demo_does_not_start():
    names = {n.name for n in launched_nodes(REPO / "launch" / "demo.launch")}
    drawn = {t for t in _svg_titles() if t.startswith("/") and "->" not in t}
    assert drawn <= names, f"docs/architecture.svg draws {sorted(drawn - names)}, which demo.launch no longer starts"


def test_the_loader_resolves_includes_args_and_conditions():
    nodes = {n.name: n for n in launched_nodes(REPO / "launch" / "demo.launch", ["viz:=false"])}
    assert "/plan_viz" not in nodes                      # <node if="$(arg viz)">
    assert nodes["/ariac/cell"] == LaunchedNode("/ariac/cell", "agile_cell", "cell")        # ns of an include
    assert nodes["/rosplan_planner_interface"].executable == "planner_interface"           # nested includes


def test_a_script_names_the_module_it_runs():
    assert node_module(REPO / "scripts", "knowledge_base") == "agile_cell.planning.ros.knowledge_base_node"
    assert node_module(REPO / "scripts", "no_such_script") == ""
    assert cluster_of("agile_cell.planning.ros.knowledge_base_node").startswith("agile_cell.planning")
    assert cluster_of("agile_cell.actions.demo.demo_supervisor_node").startswith("agile_cell.actions.demo")
    assert cluster_of("") == ""


def test_names_that_differ_in_one_word_are_written_once():
    cameras = [f"/ariac/logical_camera_bin{i}" for i in range(1, 6)]
    assert collapse(cameras + ["/ariac/orders"]) == ["/ariac/logical_camera_* (5)", "/ariac/orders"]
    assert collapse(["/a/x_1", "/a/x_2"]) == ["/a/x_1", "/a/x_2"]          # two stay as they are


NODES = (LaunchedNode("/cell", "pkg", "cell"), LaunchedNode("/kb", "pkg", "knowledge_base"),
         LaunchedNode("/loop", "pkg", "planning_loop"), LaunchedNode("/rosout", "rosout", "rosout"))
STATE = SystemState.from_master([
    [["/orders", ["/cell"]], ["/markers", ["/cell"]], ["/rosout", ["/cell", "/kb"]], ["/clock", ["/cell"]],
     ["/kb/status", ["/kb"]], ["/arm/goal", ["/loop"]], ["/arm/cancel", ["/loop"]], ["/arm/status", ["/cell"]],
     ["/arm/feedback", ["/cell"]], ["/arm/result", ["/cell"]]],
    [["/orders", ["/kb", "/loop"]], ["/clock", ["/kb"]], ["/kb/status", ["/loop"]], ["/arm/goal", ["/cell"]],
     ["/arm/cancel", ["/cell"]], ["/arm/status", ["/loop"]], ["/arm/feedback", ["/loop"]], ["/arm/result", ["/loop"]]],
    [["/kb/update", ["/kb"]], ["/kb/get_loggers", ["/kb"]], ["/loop/start", ["/loop"]]],
])


def test_the_graph_keeps_the_architecture_and_drops_the_noise():
    graph = build_graph(NODES, {}, STATE, {"/loop": {"knowledge_base": "kb", "max_replans": 10}})
    assert [n.name for n in graph.nodes] == ["/cell", "/kb", "/loop"]
    assert graph.topics[(("/cell",), ("/kb", "/loop"))] == ("/orders",)       # one bundle, two readers
    assert graph.topics[(("/kb",), ("/loop",))] == ("/kb/status",)
    assert graph.topics[(("/loop",), ("/cell",))] == ("/arm [action]",)     # an action is one arrow
    assert graph.unread == {"/cell": ("/markers",)}
    assert graph.services == {"/kb": ("/kb/update",), "/loop": ("/loop/start",)}
    assert graph.calls == {("/loop", "/kb"): ("~knowledge_base",)}
    assert not any(topic in NOISE_TOPICS for topics in graph.topics.values() for topic in topics)


def test_the_dot_text_renders():
    dot_text = to_dot(build_graph(NODES, {"/kb": "agile_cell.planning.ros.knowledge_base_node"}, STATE, {}), "t")
    done = subprocess.run(["dot", "-Tsvg"], input=dot_text.encode(), capture_output=True, timeout=60, check=False)
    assert done.returncode == 0, done.stderr.decode()
    assert b"~update" in done.stdout and b"pkg/knowledge_base" in done.stdout   # its own services as ~name


def test_the_command_line_passes_launch_args_on():
    options = parse_options(["--out", "x.svg", "viz:=false", "__name:=draw"])
    assert options.launch_args == ["viz:=false"] and options.out == Path("x.svg")
