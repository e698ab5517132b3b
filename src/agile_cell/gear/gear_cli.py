"""GEAR 2.1.7's ``gear.py`` command line in front of this project's cell node (no rospy here).

``rosrun osrf_gear gear.py -f A.yaml B.yaml --development-mode --no-gui`` does what GEAR's script
does up to the point where GEAR writes its Gazebo world and runs ``roslaunch``: it joins the
configuration (the positional YAML string, or the ``-f`` files concatenated in order), validates
it, writes it to ``-o/--output`` and then runs the cell node in the same process, in the
foreground, with the node's ``~`` parameters passed as rospy's ``_name:=value`` arguments.

Concatenation is GEAR's: the texts are joined and read as one YAML document, so a top-level key
that a later file repeats replaces the earlier one, keeping the earlier one's place (PyYAML's
rule for a repeated key; GEAR's ``sensors.test`` repeats ``models_to_spawn``). Only the top
level is merged: the trial loader keeps refusing a key repeated inside one section.

What GEAR refuses (a missing required entry, an unknown top-level entry, an unknown sensor type,
YAML it cannot read) is one line naming the key, exit code 1. Flags the cell cannot honour are
accepted with one warning line each (:data:`UNHONOURED_FLAGS`).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import sys
import tempfile
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence, TextIO, Tuple

import yaml

from agile_cell.sim.errors import TrialError
from agile_cell.sim.trial import load_trial_text

PROG = "gear.py"
DEFAULT_OUTPUT_DIR = "/tmp/ariac/"              # GEAR's default for the files it generates
TRIAL_PREFIX = "gear_trial_"
EXIT_CONFIG_ERROR = 1                           # GEAR's sys.exit(1) on a bad configuration

#: flag -> why the cell does not do what GEAR does with it (one warning line when it is given)
UNHONOURED_FLAGS: Dict[str, str] = {
    "--state-logging": "the cell writes no Gazebo state log",
    "--log-to-file": "the node's output goes where roslaunch or the shell sends it",
    "--visualize-sensor-views": "the PyBullet view draws no sensor views",
}

# rospy's remapping arguments (``name:=value``, ``__name:=``, ``__log:=``, ``_param:=``): what
# roslaunch adds to a node's command line; rospy.myargv filters the same ones out.
_REMAP_RE = re.compile(r"^[~_/A-Za-z][\w/~]*:=")


class ConfigError(Exception):
    """A configuration GEAR would refuse: ``key`` names the entry (dotted), ``problem`` says why."""

    def __init__(self, key: str, problem: str) -> None:
        super().__init__(f"configuration key '{key}': {problem}")
        self.key, self.problem = key, problem


def str2bool(value: str) -> bool:
    """GEAR's spelling of booleans on the command line (``-l true``, ``--state-logging=no``)."""
    lowered = value.lower()
    if lowered in ("yes", "true", "t", "y", "1"):
        return True
    if lowered in ("no", "false", "f", "n", "0"):
        return False
    raise argparse.ArgumentTypeError("Boolean value expected.")


def build_parser() -> argparse.ArgumentParser:
    """GEAR 2.1.7's arguments, with its names, defaults and help (the help says what they do here)."""
    parser = argparse.ArgumentParser(
        prog=PROG, description="Runs this project's simulated ARIAC 2018 cell on a GEAR 2.1.7 configuration.")
    add = parser.add_argument
    add("-n", "--dry-run", action="store_true", default=False,
        help="print the joined configuration, but do not write it or run the cell")
    add("-v", "--verbose", action="store_true", default=False,
        help="print the configuration used")
    add("-o", "--output", default=DEFAULT_OUTPUT_DIR,
        help="directory in which to write the joined configuration the cell runs")
    add("--development-mode", "-d", action="store_true", default=False,
        help="offer the development-mode services and topics (default: competition mode)")
    add("--no-gui", action="store_true", default=False, help="don't open the PyBullet GUI")
    add("-l", "--state-logging", action="store", type=str2bool, nargs="?",
        help="accepted for GEAR's sake: no state log is written")
    add("--log-to-file", action="store_true", default=False, help="accepted for GEAR's sake: no effect")
    add("--visualize-sensor-views", action="store_true", default=False,
        help="accepted for GEAR's sake: no effect")
    add("--fill-demo-shipment", action="store_true", default=False,
        help="fill the first shipping box with the requested shipment on competition start")
    exclusive = parser.add_mutually_exclusive_group(required=False)
    exclusive.add_argument("config", nargs="?", metavar="CONFIG", help="yaml string that is the configuration")
    exclusive.add_argument("-f", "--file", nargs="+",
                           help="list of paths to yaml files that contain the configuration "
                                "(contents will be concatenated)")
    return parser


def split_ros_args(argv: Sequence[str]) -> Tuple[List[str], List[str]]:
    """``(ros_args, own_args)``: rospy's remapping arguments apart from gear.py's own."""
    ros_args = [arg for arg in argv if _REMAP_RE.match(arg)]
    return ros_args, [arg for arg in argv if not _REMAP_RE.match(arg)]


def concatenate(texts: Sequence[str]) -> str:
    """The texts joined as GEAR joins its files; a file without a final newline gets one, so its
    last line does not run into the next file's first (GEAR would read a broken document)."""
    return "".join(text if not text or text.endswith("\n") else text + "\n" for text in texts)


def merge_top_level(text: str) -> Optional[yaml.MappingNode]:
    """The YAML node of ``text`` with each repeated top-level key kept once: at its first place,
    with its last value (as PyYAML builds the dict). None for an empty document.

    Raises:
        ConfigError: not YAML, several documents, or not a mapping at the top.
    """
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1} of the joined files" if mark else ""
        problem = getattr(error, "problem", None) or str(error)
        raise ConfigError("<file>", f"YAML syntax error{where}: {problem}") from None
    if root is None or (isinstance(root, yaml.ScalarNode) and root.tag == "tag:yaml.org,2002:null"):
        return None
    if not isinstance(root, yaml.MappingNode):
        raise ConfigError("<root>", "the configuration must be a mapping of top-level entries")
    places: Dict[Any, int] = {}
    pairs: List[Tuple[yaml.Node, yaml.Node]] = []
    for key_node, value_node in root.value:
        key = key_node.value if isinstance(key_node, yaml.ScalarNode) else id(key_node)
        if key in places:
            pairs[places[key]] = (pairs[places[key]][0], value_node)
        else:
            places[key] = len(pairs)
            pairs.append((key_node, value_node))
    root.value = pairs
    return root


def set_options(root: Optional[yaml.MappingNode], overrides: Dict[str, bool]) -> Optional[yaml.MappingNode]:
    """``options.<name>: <bool>`` set in the node for each override (GEAR's flags override the
    file's options); the ``options`` entry is made if there is none."""
    if not overrides:
        return root
    if root is None:
        root = yaml.MappingNode("tag:yaml.org,2002:map", [])
    options = next((value for key, value in root.value if getattr(key, "value", None) == "options"), None)
    if options is None or (isinstance(options, yaml.ScalarNode) and options.tag == "tag:yaml.org,2002:null"):
        fresh = yaml.MappingNode("tag:yaml.org,2002:map", [])
        root.value = [(k, v) for k, v in root.value if getattr(k, "value", None) != "options"]
        root.value.append((yaml.ScalarNode("tag:yaml.org,2002:str", "options"), fresh))
        options = fresh
    if not isinstance(options, yaml.MappingNode):
        return root                      # the loader refuses a non-mapping 'options' and names it
    for name, value in overrides.items():
        scalar = yaml.ScalarNode("tag:yaml.org,2002:bool", "true" if value else "false")
        options.value = [(k, v) for k, v in options.value if getattr(k, "value", None) != name]
        options.value.append((yaml.ScalarNode("tag:yaml.org,2002:str", name), scalar))
    return root


def to_text(root: Optional[yaml.MappingNode]) -> str:
    """The node as YAML text; ``{}`` for an empty configuration (the loader refuses an empty file)."""
    if root is None or not root.value:
        return "{}\n"
    return yaml.serialize(root, Dumper=yaml.SafeDumper)


@dataclass(frozen=True)
class Plan:
    """What gear.py does for one command line: the trial text, the node's parameters, warnings."""

    trial_text: str
    params: Dict[str, Any]
    warnings: Tuple[str, ...] = ()
    verbose: bool = False
    dry_run: bool = False
    output_dir: str = DEFAULT_OUTPUT_DIR
    ros_args: Tuple[str, ...] = field(default_factory=tuple)


def plan(argv: Sequence[str], read_file: Callable[[str], str], display: Optional[str]) -> Plan:
    """Parse ``argv`` (without the program name) and build the configuration the cell will run.

    ``read_file(path)`` reads a ``-f`` file; ``display`` is $DISPLAY (no GUI without one).

    Raises:
        ConfigError: a configuration GEAR refuses, or one the trial loader refuses (key named).
        SystemExit: argparse's own refusal of the command line (exit code 2) or ``--help``.
    """
    ros_args, own_args = split_ros_args(argv)
    args = build_parser().parse_args(own_args)
    texts = [args.config or ""]
    for path in args.file or ():
        try:
            texts.append(read_file(path))
        except OSError as error:
            raise ConfigError("-f", f"cannot read {path}: {error.strerror or error}") from None
    warnings: List[str] = []
    overrides: Dict[str, bool] = {}
    if args.state_logging is not None:
        overrides["gazebo_state_logging"] = args.state_logging
        if args.state_logging:
            warnings.append(_unhonoured("--state-logging"))
    if args.fill_demo_shipment:
        overrides["fill_demo_shipment"] = True
    if args.visualize_sensor_views:
        overrides["visualize_sensor_views"] = True
        warnings.append(_unhonoured("--visualize-sensor-views"))
    if args.log_to_file:
        warnings.append(_unhonoured("--log-to-file"))
    trial_text = to_text(set_options(merge_top_level(concatenate(texts)), overrides))
    try:
        trial = load_trial_text(trial_text, " + ".join(args.file or ["<config>"]))
    except TrialError as error:
        raise ConfigError(error.key, error.problem) from None
    gui = not args.no_gui
    if gui and not display:
        warnings.append(f"{PROG}: warning: no display ($DISPLAY unset): the PyBullet GUI stays closed "
                        f"(--no-gui says so)")
        gui = False
    params: Dict[str, Any] = {"gui": gui, "development_mode": bool(args.development_mode)}
    if trial.options.unthrottled_physics_update:
        params["real_time_factor"] = 0.0           # GEAR's unthrottled physics: as fast as it can
    return Plan(trial_text, params, tuple(warnings), args.verbose, args.dry_run, args.output, tuple(ros_args))


def _unhonoured(flag: str) -> str:
    return f"{PROG}: warning: {flag} accepted but not honoured: {UNHONOURED_FLAGS[flag]}"


def node_argv(program: str, ros_args: Sequence[str], params: Dict[str, Any]) -> List[str]:
    """The cell node's argv: the remapping arguments gear.py got (``__name:=``, ``__log:=``...)
    and one ``_param:=value`` per parameter (JSON is YAML, which is how rospy reads them)."""
    return [program, *ros_args, *(f"_{name}:={json.dumps(value)}" for name, value in params.items())]


def write_trial(output_dir: str, text: str) -> str:
    """Write the joined configuration into ``output_dir`` (made if missing); its path.

    A name of its own per run, so two runs at once never read each other's trial.

    Raises:
        ConfigError: ``output_dir`` exists and is not a directory, or cannot be written.
    """
    if os.path.exists(output_dir) and not os.path.isdir(output_dir):
        raise ConfigError("-o", f"the output directory {output_dir} exists but is not a directory")
    try:
        os.makedirs(output_dir, exist_ok=True)
        handle, path = tempfile.mkstemp(prefix=TRIAL_PREFIX, suffix=".yaml", dir=output_dir)
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            stream.write(text)
    except OSError as error:
        raise ConfigError("-o", f"cannot write into {output_dir}: {error.strerror or error}") from None
    return path


def _read_file(path: str) -> str:
    with open(path, "r", encoding="utf-8") as stream:
        return stream.read()


def main(argv: Sequence[str], run_node: Callable[[List[str]], Any], program: str = PROG,
         out: TextIO = sys.stdout, err: TextIO = sys.stderr) -> int:
    """gear.py: plan, write the trial, run ``run_node(node_argv)`` in the foreground; the exit code.

    ``argv`` is the command line without the program name, remapping arguments included.
    """
    try:
        chosen = plan(argv, _read_file, os.environ.get("DISPLAY"))
    except ConfigError as error:
        print(f"{PROG}: error: {error}", file=err)
        return EXIT_CONFIG_ERROR
    for warning in chosen.warnings:
        print(warning, file=err)
    if chosen.verbose:
        print(yaml.safe_dump({"Using configuration": yaml.safe_load(chosen.trial_text)},
                             default_flow_style=False, sort_keys=False), file=out)
    if chosen.dry_run:
        print(chosen.trial_text, end="", file=out)
        return 0
    try:
        trial_path = write_trial(chosen.output_dir, chosen.trial_text)
    except ConfigError as error:
        print(f"{PROG}: error: {error}", file=err)
        return EXIT_CONFIG_ERROR
    print(f"writing file {trial_path}", file=out, flush=True)
    try:
        run_node(node_argv(program, chosen.ros_args, dict(chosen.params, trial=trial_path)))
    except KeyboardInterrupt:
        pass                               # Ctrl-C before the node took over its signals
    finally:
        try:
            os.remove(trial_path)
        except OSError:
            pass
    return 0
