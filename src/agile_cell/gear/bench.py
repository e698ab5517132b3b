"""How fast the cell node steps, and where its step time goes (``scripts/bench_sim``).

One run, headless, on its own ROS master (a free port) with a listener process subscribed to
every topic the node publishes (so every image is computed and every message sent, as with the
demo's clients; more on ``/clock`` and on ``~clock_coarse``, as many as in ``demo.launch``):
the default trial, the competition started, the arm following a long trajectory (rail end to end
and back, cubic points), the suction on and the belt moving (its direction flips every
``BELT_FLIP_S``). After ``WARM_UP_S`` untimed, three phases of ``--sim-s`` sim seconds each:

1. *profiled*: every part of :meth:`CellLoop.spin_once` timed (wrapped on the instance), one
   line per part as a share of the loop's step time;
2. *timed*: the same loop unwrapped at ``real_time_factor`` 0, the figure of the last line;
   the CPU time it took, of the node and of the listener processes, per sim second: on a
   machine whose cores are all busy, sim-s per wall-s cannot exceed the cores over their sum
   (the listeners stand for the clients: every message the node sends, one of them reads);
3. *bare*: a second cell of the same trial (same bodies, same engine settings) stepped by
   ``pybullet.stepSimulation`` alone.

``--cprofile N`` also prints the N most expensive functions (cProfile, own time) of phase 2.
"""
from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import socket
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import pybullet as p
import rosgraph
import rospy

from agile_cell.gear.bench_listener import LISTENER_NAME
from agile_cell.gear.cell_loop import CellLoop
from agile_cell.gear.config import CellNodeConfig
from agile_cell.sim.arm import HOME_POSITIONS, JOINT_NAMES, TrajectoryPoint, smooth_move_points
from agile_cell.sim.cell import Cell
from agile_cell.sim.trial import load_trial
from agile_cell.node_init import init_rospy

DEFAULT_TRIAL = os.path.join(os.path.dirname(__file__), "..", "..", "..", "config", "trials", "default.yaml")
BELT_FLIP_S = 4.0
WARM_UP_S = 3.0
BELT_POWER = 100.0
MASTER_WAIT_S = 30.0
LISTENER_WAIT_S = 120.0         # ten rospy processes starting on a loaded machine
NODE_NAME = "bench_sim"

#: rospy nodes of demo.launch on /clock (use_sim_time): cell_actions
DEMO_CLOCK_CLIENTS = 1
#: and on the cell's ~clock_coarse (demo.launch remaps /clock): the planning system's six nodes,
#: the knowledge population, plan_viz and the supervisor
DEMO_COARSE_CLOCK_CLIENTS = 9
#: (label, owner path from the node, method): what phase 1 times, in step order
PARTS: Tuple[Tuple[str, str, str], ...] = (
    ("jobs (queued commands)", "queue", "run_pending"),
    ("arm motor targets", "cell.arm", "update"),
    ("belt drive", "cell.conveyor", "apply"),
    ("physics (stepSimulation)", "cell", "step_physics"),
    ("gripper + drop challenge", "cell.gripper", "update"),
    ("gripper + drop challenge", "cell.drop_challenge", "update"),
    ("sensors: break beams", "cell.beams", "update"),
    ("sensors: box contents", "cell", "_refresh_contents"),
    ("sensors: camera images", "cell", "logical_camera"),
    ("sensors: camera images", "cell", "quality_control"),
    ("drone + competition", "cell.drone", "update"),
    ("drone + competition", "cell", "_update_competition"),
    ("ROS publishing", "publishers", "publish_due"),
    ("TF", "tf", "publish_due"),
)
#: parts timed inside another timed part: their time is taken off the outer one
NESTED = {"sensors: camera images": "ROS publishing"}


class PartTimer:
    """Wall time per label of wrapped methods (instance attributes shadow the class's)."""

    def __init__(self) -> None:
        self.seconds: Dict[str, float] = defaultdict(float)
        self._undo: List[Tuple[object, str]] = []

    def wrap(self, owner: object, method: str, label: str) -> None:
        """Time ``owner.method`` under ``label`` until :meth:`unwrap`."""
        inner = getattr(owner, method)
        seconds = self.seconds
        clock = time.perf_counter

        def timed(*args, **kwargs):
            start = clock()
            try:
                return inner(*args, **kwargs)
            finally:
                seconds[label] += clock() - start

        setattr(owner, method, timed)
        self._undo.append((owner, method))

    def unwrap(self) -> None:
        """Restore every wrapped method."""
        for owner, method in reversed(self._undo):
            delattr(owner, method)
        self._undo = []

    def shares(self, total_s: float) -> List[Tuple[str, float]]:
        """(label, share of ``total_s``) in step order, nested time moved to its own label,
        the rest as ``loop (rest)``."""
        own = dict(self.seconds)
        for inner, outer in NESTED.items():
            if outer in own and inner in own:
                own[outer] -= own[inner]
        labels = list(dict.fromkeys(label for label, _, _ in PARTS))
        rows = [(label, own.get(label, 0.0) / total_s) for label in labels]
        rows.append(("loop (rest)", max(total_s - sum(own.values()), 0.0) / total_s))
        return rows


def long_trajectory(sim_s: float) -> List[TrajectoryPoint]:
    """Rail end to end and back (cubic, rest to rest, half speed) for at least ``sim_s``."""
    left, right = list(HOME_POSITIONS), list(HOME_POSITIONS)
    left[0], right[0] = -1.6, 1.6
    left[1], right[1] = 0.4, -0.4
    points, start, time_s = [], list(HOME_POSITIONS), 0.0
    goals = [right, left]
    while time_s < sim_s:
        goal = goals[len(points) % 2]
        time_s += smooth_move_points(start, goal, 0.5)[0].time_from_start_s
        points.append(TrajectoryPoint(time_s, tuple(goal), (0.0,) * len(JOINT_NAMES)))
        start = goal
    return points


def _owner(node: CellLoop, path: str) -> object:
    owner: object = node
    for name in path.split("."):
        owner = getattr(owner, name)
    return owner


def run_loop(node: CellLoop, sim_s: float, flip_s: float = BELT_FLIP_S) -> float:
    """Spin ``node`` for ``sim_s`` sim seconds, flipping the belt every ``flip_s``; wall s."""
    cell = node.cell
    end_s = cell.sim_time_s + sim_s
    next_flip_s = cell.sim_time_s + flip_s
    start = time.perf_counter()
    while cell.sim_time_s < end_s - 1e-9:
        now_s = node.spin_once()
        if now_s >= next_flip_s:
            next_flip_s += flip_s
            cell.set_conveyor_power(-cell.conveyor.power or BELT_POWER)
    return time.perf_counter() - start


def bare_pybullet(trial_path: str, physics_dt_s: float, sim_s: float) -> float:
    """Sim s per wall s of ``stepSimulation`` alone over a fresh cell of the trial, after
    ``WARM_UP_S`` untimed (resting parts fall asleep, as in the node's warm-up)."""
    with Cell(load_trial(trial_path), physics_dt_s=physics_dt_s) as cell:
        for _ in range(int(round(WARM_UP_S / physics_dt_s))):
            p.stepSimulation(physicsClientId=cell.client)
        steps = int(round(sim_s / physics_dt_s))
        start = time.perf_counter()
        for _ in range(steps):
            p.stepSimulation(physicsClientId=cell.client)
        return steps * physics_dt_s / (time.perf_counter() - start)


def process_cpu_s(pid: int) -> float:
    """User + system CPU seconds of process ``pid`` so far (all its threads; 0 once it is gone)."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as stat:
            fields = stat.read().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")   # utime, stime


def _stop(processes: Sequence[subprocess.Popen], timeout_s: float = 10.0) -> None:
    """SIGTERM, then SIGKILL what has not ended within ``timeout_s``."""
    for process in processes:
        process.terminate()
    for process in processes:
        try:
            process.wait(timeout_s)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout_s)


def _free_port() -> int:
    probe = socket.socket()
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()
    return port


def _wait_for(condition: Callable[[], bool], timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise RuntimeError(f"bench_sim: {what} within {timeout_s:g} s")
        time.sleep(0.05)


def _master_up() -> bool:
    try:
        rosgraph.Master("/bench_sim_probe").getPid()
        return True
    except (OSError, rosgraph.MasterException):
        return False


def _cell_topics() -> List[str]:
    publishers, _, _ = rosgraph.Master("/bench_sim_probe").getSystemState()
    return sorted(topic for topic, nodes in publishers
                  if f"/{NODE_NAME}" in nodes and not topic.startswith(f"/{NODE_NAME}/")
                  and topic != "/rosout")


def _cpu_now(listeners: Sequence[subprocess.Popen]) -> Tuple[float, float, float]:
    """CPU seconds so far: (this process, its simulation thread, the listener processes)."""
    return (time.process_time(), time.thread_time(), sum(process_cpu_s(proc.pid) for proc in listeners))


def _all_connected(topics: Sequence[str], clients: int) -> bool:
    """Every topic has a listener and /clock has ``clients`` (as the master says; the node's
    publishers connect when the subscribers call them, a moment later: see the wait on them)."""
    _, subscribers, _ = rosgraph.Master("/bench_sim_probe").getSystemState()
    listening = {topic: sum(LISTENER_NAME in name for name in nodes) for topic, nodes in subscribers}
    return all(listening.get(topic, 0) > 0 for topic in topics) and listening.get("/clock", 0) >= clients


def bench(trial_path: str, sim_s: float, cprofile_rows: int, clients: int,
          coarse_clients: int = DEMO_COARSE_CLOCK_CLIENTS) -> List[str]:
    """Run the three phases in this process (master and listener already up); report lines."""
    rospy.set_param("/use_sim_time", True)
    init_rospy(NODE_NAME, disable_signals=True)
    config = CellNodeConfig(trial_path=trial_path, real_time_factor=0.0, print_score=False)
    cell = Cell(load_trial(trial_path), physics_dt_s=config.physics_dt_s, seed=config.seed)
    node = CellLoop(cell, config)
    try:
        topics = _cell_topics()
        listeners = [subprocess.Popen([sys.executable, "-m", "agile_cell.gear.bench_listener",
                                       *(topics if index == 0 else ["/clock"])],
                                      stdout=subprocess.DEVNULL)
                     for index in range(clients)]
        coarse_topic = node.publishers.coarse_clock.resolved_name
        listeners += [subprocess.Popen([sys.executable, "-m", "agile_cell.gear.bench_listener", coarse_topic,
                                        f"/clock:={coarse_topic}"],      # rospy's own clock too, as in the demo
                                       stdout=subprocess.DEVNULL)
                      for _ in range(coarse_clients)]
        try:
            _wait_for(lambda: _all_connected(topics, clients), LISTENER_WAIT_S, "the listeners did not connect")
            _wait_for(lambda: node.publishers.clock.get_num_connections() >= clients
                      and node.publishers.coarse_clock.get_num_connections() >= coarse_clients
                      and node.tf.has_listeners, LISTENER_WAIT_S, "the listeners did not connect")
            cell.start_competition()
            node.spin_once()
            cell.set_gripper(True)
            cell.set_conveyor_power(BELT_POWER)
            ok, why = cell.command_arm(JOINT_NAMES, long_trajectory(3.0 * sim_s + 5.0))
            if not ok:
                raise RuntimeError(f"bench_sim: the arm refused the trajectory: {why}")
            run_loop(node, WARM_UP_S)        # untimed: resting parts fall asleep
            timer = PartTimer()
            for label, path, method in PARTS:
                timer.wrap(_owner(node, path), method, label)
            profiled_wall_s = run_loop(node, sim_s)
            timer.unwrap()
            profiler = cProfile.Profile() if cprofile_rows else None
            if profiler is not None:
                profiler.enable()
            cpu_before = _cpu_now(listeners)
            timed_wall_s = run_loop(node, sim_s)
            cpu = [after - before for after, before in zip(_cpu_now(listeners), cpu_before)]
            if profiler is not None:
                profiler.disable()
        finally:
            _stop(listeners)
    finally:
        node.close()
        cell.close()
    bare_factor = bare_pybullet(trial_path, config.physics_dt_s, sim_s)
    steps = int(round(sim_s / config.physics_dt_s))
    lines = [f"trial {os.path.basename(trial_path)}, {len(topics)} topics listened to, /clock by {clients}, "
             f"{os.path.basename(coarse_topic)} by {coarse_clients}, {steps} steps "
             f"per phase, step time {1e6 * profiled_wall_s / steps:.0f} us (profiled), "
             f"{1e6 * timed_wall_s / steps:.0f} us (timed)"]
    for label, share in timer.shares(profiled_wall_s):
        lines.append(f"  {label:<28s} {100.0 * share:5.1f} %")
    factor = sim_s / timed_wall_s
    lines.append(f"bare PyBullet, same bodies: {bare_factor:.2f} x real time; the node reaches "
                 f"{factor / bare_factor:.2f} of it")
    node_cpu, thread_cpu, listener_cpu = (value / sim_s for value in cpu)
    lines.append(f"CPU per sim-s in the timed phase: the node {node_cpu:.3f} s (its simulation thread "
                 f"{thread_cpu:.3f}), the listeners {listener_cpu:.3f} s; at real_time_factor 10 they "
                 f"would need {10.0 * (node_cpu + listener_cpu):.1f} cores ({os.cpu_count()} here)")
    if profiler is not None:
        stream = _Lines()
        pstats.Stats(profiler, stream=stream).sort_stats("tottime").print_stats(cprofile_rows)
        lines += ["cProfile of the timed phase (own time):"] + stream.lines
    lines.append(f"real_time_factor: {factor:.2f}")
    return lines


class _Lines:
    """A write()-able that keeps the non-empty lines (for pstats)."""

    def __init__(self) -> None:
        self.lines: List[str] = []
        self._partial = ""

    def write(self, text: str) -> None:
        self._partial += text
        *done, self._partial = self._partial.split("\n")
        self.lines += ["  " + line.rstrip() for line in done if line.strip()]


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point; prints the report, the last line ``real_time_factor: X``."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trial", default=DEFAULT_TRIAL, help="trial YAML (default: the default trial)")
    parser.add_argument("--sim-s", type=float, default=15.0, help="sim seconds of each phase")
    parser.add_argument("--cprofile", type=int, default=0, metavar="N", help="print the N top functions")
    parser.add_argument("--clients", type=int, default=DEMO_CLOCK_CLIENTS,
                        help="processes subscribed to /clock (the first one to every topic)")
    parser.add_argument("--coarse-clients", type=int, default=DEMO_COARSE_CLOCK_CLIENTS,
                        help="processes subscribed to the cell's ~clock_coarse")
    args = parser.parse_args(argv)
    port = _free_port()
    with tempfile.TemporaryDirectory(prefix="bench_sim_") as home:
        os.environ.update(ROS_MASTER_URI=f"http://localhost:{port}", ROS_HOME=home, ROS_LOG_DIR=home)
        master = subprocess.Popen(["roscore", "-p", str(port)], stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)
        try:
            _wait_for(_master_up, MASTER_WAIT_S, "no ROS master came up")
            lines = bench(os.path.abspath(args.trial), args.sim_s, args.cprofile, max(args.clients, 1),
                          max(args.coarse_clients, 0))
        finally:
            _stop([master], 15.0)
    print("\n".join(lines), flush=True)
    return 0
