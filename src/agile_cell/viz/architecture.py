"""The architecture picture (docs/architecture.svg): the launched nodes, grouped by the package
their code lives in, and the topics and services between them, as graphviz DOT text.

Pure: the inputs are what roslaunch's loader says a launch file starts (``LaunchedNode``) and what
a ROS master reports while it runs (``SystemState``, rosgraph's ``getSystemState`` triple); the
ROS side that gathers them is ``agile_cell.viz.architecture_capture``. The unit tests parse the
launch files statically and check that the checked-in picture names every node, so a node added
without drawing the picture again fails them.

ROS 1's master knows who publishes and subscribes a topic and who provides a service, but not who
calls one; a service call is drawn where one of the caller's private parameters names the provider
node or one of its services (a ``knowledge_base`` parameter, the planning loop's ``resense_service``).
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, FrozenSet, Iterable, List, Mapping, Sequence, Tuple

#: topics every node has or that every node reads, which say nothing about the architecture
NOISE_TOPICS: FrozenSet[str] = frozenset({"/rosout", "/rosout_agg", "/clock", "/ariac/cell/clock_coarse",
                                          "/tf", "/tf_static"})
#: services every rospy node (or tf2 listener) offers
NOISE_SERVICE_SUFFIXES: Tuple[str, ...] = ("/get_loggers", "/set_logger_level", "/tf2_frames")
NOISE_NODES: FrozenSet[str] = frozenset({"/rosout"})
#: one colour per publisher, so a reader can follow a node's topics through the crossings
TOPIC_COLOURS: Tuple[str, ...] = ("#1f5fa8", "#2e8b57", "#8b3a8b", "#b8860b", "#c0392b", "#00838f", "#5d4037",
                                  "#3949ab", "#6b8e23", "#ad1457", "#37474f")
#: the action topics of one actionlib action
ACTION_SUFFIXES: Tuple[str, ...] = ("/goal", "/cancel", "/status", "/feedback", "/result")
_NODE_IMPORT = re.compile(r"^from (agile_cell\.[\w.]+) import main$", re.M)
#: (package prefix, cluster title) from the most specific; the layout table of the README
CLUSTERS: Tuple[Tuple[str, str], ...] = (
    ("agile_cell.gear", "agile_cell.gear: the simulated cell, GEAR's interface"),
    ("agile_cell.planning", "agile_cell.planning: the ROSPlan-named planning system"),
    ("agile_cell.actions.demo", "agile_cell.actions.demo: the demo's supervisor"),
    ("agile_cell.actions", "agile_cell.actions: sensing into the knowledge base, the action interfaces"),
    ("agile_cell.viz", "agile_cell.viz: pictures"),
)


@dataclass(frozen=True)
class LaunchedNode:
    """A node a launch file starts: its resolved name and the ROS package and executable it runs."""
    name: str
    package: str
    executable: str


@dataclass(frozen=True)
class SystemState:
    """What a master reports: topic -> publishers, topic -> subscribers, service -> providers."""
    publishers: Mapping[str, Tuple[str, ...]]
    subscribers: Mapping[str, Tuple[str, ...]]
    services: Mapping[str, Tuple[str, ...]]

    @classmethod
    def from_master(cls, triple: Sequence[Sequence[Sequence[object]]]) -> "SystemState":
        """From ``rosgraph.Master.getSystemState()``'s ``[publishers, subscribers, services]``."""
        publishers, subscribers, services = ({str(name): tuple(sorted(str(n) for n in nodes)) for name, nodes in part}
                                             for part in triple)
        return cls(publishers, subscribers, services)

    def nodes(self) -> FrozenSet[str]:
        """Every node the master names."""
        return frozenset(n for part in (self.publishers, self.subscribers, self.services)
                         for nodes in part.values() for n in nodes)


@dataclass(frozen=True)
class Graph:
    """The picture's content, noise removed.

    ``topics``: (publishers, subscribers) -> the topics they share, one bundle per such pair;
    ``unread``: node -> the topics it publishes that no node of the launch reads (for outside clients);
    ``services``: provider -> its services; ``calls``: (caller, provider) -> the parameters naming it.
    """
    nodes: Tuple[LaunchedNode, ...]
    modules: Mapping[str, str]
    topics: Mapping[Tuple[Tuple[str, ...], Tuple[str, ...]], Tuple[str, ...]]
    unread: Mapping[str, Tuple[str, ...]]
    services: Mapping[str, Tuple[str, ...]]
    calls: Mapping[Tuple[str, str], Tuple[str, ...]] = field(default_factory=dict)


def node_module(scripts_dir: Path, executable: str) -> str:
    """The ``agile_cell`` module whose ``main`` the script ``executable`` runs ('' if none or not ours)."""
    path = Path(scripts_dir) / executable
    if not path.is_file():
        return ""
    match = _NODE_IMPORT.search(path.read_text(encoding="utf-8", errors="replace"))
    return match.group(1) if match else ""


def cluster_of(module: str) -> str:
    """The cluster title of a node running ``module`` ('' for a node that is not the project's)."""
    for prefix, title in CLUSTERS:
        if module == prefix or module.startswith(prefix + "."):
            return title
    return ""


def _is_action_topic(topic: str, topics: Iterable[str]) -> bool:
    base = topic.rsplit("/", 1)[0]
    return topic.endswith(ACTION_SUFFIXES) and all(base + s in topics for s in ACTION_SUFFIXES)


def collapse(names: Iterable[str], min_group: int = 3) -> List[str]:
    """Names that differ in one ``/``- or ``_``-separated word written once with ``*`` there.

    ``/a/camera_bin1`` .. ``/a/camera_bin3`` -> ``/a/camera_* (3)``; other names unchanged; sorted.
    """
    remaining = sorted(set(names))
    out: List[str] = []
    while remaining:
        best: List[str] = []
        best_pattern = ""
        for name in remaining:
            words = re.split(r"([/_])", name)
            for index in range(0, len(words), 2):
                pattern = "".join(words[:index] + ["*"] + words[index + 1:])
                group = [n for n in remaining if _fits(n, pattern)]
                if len(group) > len(best):
                    best, best_pattern = group, pattern
        if len(best) >= min_group:
            out.append(f"{best_pattern} ({len(best)})")
            remaining = [n for n in remaining if n not in best]
        else:
            out.extend(remaining)
            remaining = []
    return sorted(out)


def _fits(name: str, pattern: str) -> bool:
    regex = "".join("[^/_]+" if part == "*" else re.escape(part) for part in re.split(r"(\*)", pattern))
    return re.fullmatch(regex, name) is not None


def _relative_names(caller: str, value: str) -> Tuple[str, ...]:
    """The absolute names a parameter value of node ``caller`` may mean."""
    if value.startswith("/"):
        return (value,)
    namespace = caller.rsplit("/", 1)[0] or ""
    return (f"{namespace}/{value}", f"/{value}")


def build_graph(launched: Sequence[LaunchedNode], modules: Mapping[str, str], state: SystemState,
                params: Mapping[str, Mapping[str, object]]) -> Graph:
    """The picture's content from the launch's nodes, their modules, the master's state and each
    node's private parameters (node name -> {parameter: value})."""
    names = {node.name for node in launched} - NOISE_NODES
    bundles: Dict[Tuple[Tuple[str, ...], Tuple[str, ...]], List[str]] = {}
    unread: Dict[str, List[str]] = {}
    every_topic = set(state.publishers) | set(state.subscribers)
    for topic, publishers in sorted(state.publishers.items()):
        if topic in NOISE_TOPICS:
            continue
        shown = topic.rsplit("/", 1)[0] + " [action]" if _is_action_topic(topic, every_topic) else topic
        writers = tuple(sorted(p for p in publishers if p in names))
        readers = tuple(sorted(r for r in state.subscribers.get(topic, ()) if r in names and r not in writers))
        if not writers:
            continue
        if not readers:
            for writer in writers:
                unread.setdefault(writer, []).append(shown)
            continue
        bundles.setdefault((writers, readers), [])
        if shown not in bundles[(writers, readers)]:
            bundles[(writers, readers)].append(shown)
    services: Dict[str, List[str]] = {}
    for service, providers in state.services.items():
        if service.endswith(NOISE_SERVICE_SUFFIXES):
            continue
        for provider in providers:
            if provider in names:
                services.setdefault(provider, []).append(service)
    calls: Dict[Tuple[str, str], List[str]] = {}
    for caller in sorted(names):
        for key, value in sorted(params.get(caller, {}).items()):
            if not isinstance(value, str) or not value:
                continue
            for candidate in _relative_names(caller, value):
                provider = _provider_of(candidate, services)
                if provider and provider != caller:
                    calls.setdefault((caller, provider), []).append(f"~{key}")
                    break
    return Graph(nodes=tuple(n for n in launched if n.name in names), modules=dict(modules),
                 topics={k: tuple(collapse(v)) for k, v in bundles.items()},
                 unread={k: tuple(collapse(v)) for k, v in unread.items()},
                 services={k: tuple(collapse(sorted(v))) for k, v in services.items()},
                 calls={k: tuple(v) for k, v in calls.items()})


def _provider_of(name: str, services: Mapping[str, Sequence[str]]) -> str:
    """The node providing service ``name``, or the node called ``name`` if it provides any ('')."""
    for provider, offered in services.items():
        if name in offered or name == provider:
            return provider
    return ""


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _lines(texts: Sequence[str]) -> str:
    """A DOT string of one line per text (each quoted, ``\\l``: left-aligned)."""
    return '"' + "".join(t.replace("\\", "\\\\").replace('"', '\\"') + "\\l" for t in texts) + '"'


def _html(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _private(node: str, name: str) -> str:
    """``name`` as ROS's private name (``~x``) when it lies in ``node``'s namespace."""
    return "~" + name[len(node) + 1:] if name.startswith(node + "/") else name


def _node_label(node: LaunchedNode, module: str, services: Sequence[str], unread: Sequence[str]) -> str:
    rows = [f'<TR><TD><B>{_html(node.name)}</B></TD></TR>',
            f'<TR><TD><FONT POINT-SIZE="10">{_html(node.package)}/{_html(node.executable)}</FONT></TD></TR>']
    if module:
        rows.append(f'<TR><TD><FONT POINT-SIZE="9" COLOR="#555555">{_html(module)}</FONT></TD></TR>')
    for title, names, colour in (("services", services, "#f1f1f1"), ("also publishes", unread, "#fff8e0")):
        if names:
            listed = "".join(f'<BR ALIGN="LEFT"/>{_html(n)}' for n in names)
            rows.append(f'<TR><TD BGCOLOR="{colour}" ALIGN="LEFT"><FONT POINT-SIZE="9">{title}:{listed}'
                        '<BR ALIGN="LEFT"/></FONT></TD></TR>')
    return '<<TABLE BORDER="0" CELLBORDER="0" CELLSPACING="0" CELLPADDING="2">' + "".join(rows) + "</TABLE>>"


def to_dot(graph: Graph, title: str = "") -> str:
    """DOT text of ``graph``: one cluster per package; a topic bundle is an edge (one reader) or a
    small node with an edge to each reader, in its publisher's colour; service calls are dashed."""
    lines = ["digraph architecture {",
             '  graph [rankdir=TB, fontname="Helvetica", fontsize=14, nodesep=0.3, ranksep=0.5, newrank=true, '
             f'labelloc=t, label={_quote(title)}];',
             '  node [shape=box, style="rounded,filled", fillcolor="#ffffff", fontname="Helvetica", fontsize=11];',
             '  edge [fontname="Helvetica", fontsize=9, color="#4a6a8a"];']
    by_cluster: Dict[str, List[LaunchedNode]] = {}
    for node in graph.nodes:
        by_cluster.setdefault(cluster_of(graph.modules.get(node.name, "")), []).append(node)
    for index, (cluster, members) in enumerate(sorted(by_cluster.items())):
        indent = "  "
        if cluster:
            lines += [f"  subgraph cluster_{index} {{",
                      f'    label={_quote(cluster)}; style="rounded,filled"; fillcolor="#eef4fb"; color="#8aa9cc";']
            indent = "    "
        for node in sorted(members, key=lambda n: n.name):
            label = _node_label(node, graph.modules.get(node.name, ""),
                                [_private(node.name, s) for s in graph.services.get(node.name, ())],
                                [_private(node.name, t) for t in graph.unread.get(node.name, ())])
            lines.append(f"{indent}{_quote(node.name)} [label={label}];")
        if cluster:
            lines.append("  }")
    names = sorted(node.name for node in graph.nodes)
    colours = {name: TOPIC_COLOURS[i % len(TOPIC_COLOURS)] for i, name in enumerate(names)}
    for index, ((writers, readers), topics) in enumerate(sorted(graph.topics.items())):
        colour = colours.get(writers[0], TOPIC_COLOURS[0])
        pen = f'color="{colour}", fontcolor="{colour}"'
        if len(writers) == 1 and len(readers) == 1:
            lines.append(f"  {_quote(writers[0])} -> {_quote(readers[0])} [{pen}, label={_lines(topics)}];")
            continue
        bundle = f"topics_{index}"
        lines.append(f'  {bundle} [shape=plain, style="", fontsize=9, fontcolor="{colour}", label={_lines(topics)}];')
        lines += [f"  {_quote(w)} -> {bundle} [{pen}, arrowhead=none];" for w in writers]
        lines += [f"  {bundle} -> {_quote(r)} [{pen}];" for r in readers]
    for (caller, provider), why in sorted(graph.calls.items()):
        lines.append(f'  {_quote(caller)} -> {_quote(provider)} [style=dashed, constraint=false, color="#666666", '
                     f"fontcolor=\"#666666\", label={_quote('calls: ' + ', '.join(why))}];")
    lines.append("}")
    return "\n".join(lines) + "\n"
