"""``scripts/run_trials FOLDER``: run every trial in a folder end to end and print one table.

Columns: trial, game score / achievable maximum, total process time (sim s), replans, wall time
(s). The achievable maximum is ARIAC's score of the shipments the bins can fill (:func:`achievable_score`):
every shipment complete when there are enough good parts the arm can reach, otherwise the
products that are left, taken in announcement order, without the all-products bonus; a product
that would rest on two others of its box (``cell.footprints.bridging``) never counts. A benchmark (one trial
after another through ``scripts/run_demo.sh``), not a CI test. No ROS imports: it reads the
trials with :mod:`agile_cell.sim.trial` and each run's ``kpi.json``.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence

from agile_cell.cell.footprints import bridging
from agile_cell.sim.scorer import (ALL_PRODUCTS_BONUS_FACTOR, PRODUCT_ORIENTATION_POINTS, PRODUCT_POSITION_POINTS,
                                   PRODUCT_PRESENCE_POINTS)
from agile_cell.sim.trial import load_trial
from agile_cell.sim.trial_model import Trial

REPO = Path(__file__).resolve().parents[3]
RUN_DEMO = REPO / "scripts" / "run_demo.sh"
PER_PRODUCT = PRODUCT_PRESENCE_POINTS + PRODUCT_POSITION_POINTS + PRODUCT_ORIENTATION_POINTS
#: (bin, part type, xyz in the bin frame, yaw) -> the arm can pick it (the kinematics' answer; the
#: entry point passes it in, so this module needs no kinematics)
Pickable = Callable[[str, str, Sequence[float], float], bool]


@dataclass(frozen=True)
class TrialRun:
    """One trial's outcome (NaN where the run wrote no kpi.json)."""

    trial: str
    score: float
    achievable: float
    process_time_s: float
    replans: float
    wall_time_s: float
    exit_code: int


def achievable_score(trial: Trial, pickable: Optional[Pickable] = None) -> float:
    """The best ARIAC score the trial's good bin parts allow (see the module docstring); with
    ``pickable``, parts the arm cannot reach do not count."""
    left: Counter = Counter(trial.parts_available())
    if pickable is not None:
        left.subtract(p.type for p in trial.bin_parts
                      if not trial.is_faulty(p.name) and not pickable(p.bin, p.type, p.xyz_in_bin, p.rpy[2]))
    total = 0.0
    for base in trial.base_orders():
        products = trial.order_versions(base.order_id)[-1].products
        lying_over = set(bridging([(p.type, p.xyz[0], p.xyz[1], p.rpy[2]) for p in products]))
        for _ in range(max(spec.shipment_count for spec in trial.order_versions(base.order_id))):
            wanted = Counter(p.type for index, p in enumerate(products) if index not in lying_over)
            filled = {k: min(n, left[k]) for k, n in wanted.items()}
            left.subtract(filled)
            count = sum(filled.values())
            bonus = ALL_PRODUCTS_BONUS_FACTOR * len(products) if count == len(products) else 0.0
            total += count * PER_PRODUCT + bonus
    return total


def run_trial(path: Path, out_dir: Path, real_time_factor: float, pickable: Optional[Pickable] = None) -> TrialRun:
    """Run one trial through run_demo.sh (headless, no live plan picture) and read its kpi.json."""
    started = time.monotonic()
    with open(out_dir / "run.log", "w", encoding="utf-8") as log:
        code = subprocess.run(["bash", str(RUN_DEMO), str(path), str(out_dir), "0", "false", str(real_time_factor)],
                              stdout=log, stderr=subprocess.STDOUT, check=False).returncode
    wall = time.monotonic() - started
    kpi: Dict[str, object] = {}
    try:
        kpi = json.loads((out_dir / "kpi.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        pass

    def number(key: str) -> float:
        value = kpi.get(key)
        return float(value) if isinstance(value, (int, float)) else math.nan

    return TrialRun(path.stem, number("game_score"), achievable_score(load_trial(str(path)), pickable),
                    number("total_process_time"), number("replans"), wall, code)


def format_table(runs: Sequence[TrialRun]) -> str:
    """The runs as a Markdown table."""
    lines = ["| trial | score / achievable | total process time (s) | replans | wall time (s) |",
             "|---|---|---|---|---|"]
    for run in runs:
        replans = "-" if math.isnan(run.replans) else f"{run.replans:.0f}"
        note = "" if run.exit_code == 0 else f" (exit {run.exit_code})"
        lines.append(f"| {run.trial} | {run.score:g} / {run.achievable:g}{note} | {run.process_time_s:.1f} | "
                     f"{replans} | {run.wall_time_s:.0f} |")
    return "\n".join(lines)


def main(argv: Optional[Sequence[str]] = None, pickable: Optional[Pickable] = None) -> int:
    """Run every ``*.yaml`` trial of the folder (or ``--only`` some) and print the table."""
    parser = argparse.ArgumentParser(description="Run every trial in a folder and print one table.")
    parser.add_argument("folder", type=Path)
    parser.add_argument("--out", type=Path, default=Path("output/run_trials"), help="one sub-folder per trial")
    parser.add_argument("--rtf", type=float, default=1.0, help="real-time factor (0: as fast as possible)")
    parser.add_argument("--only", nargs="*", default=None, help="trial names (file stems) to run")
    args = parser.parse_args(argv)
    paths = sorted(args.folder.glob("*.yaml"))
    if args.only:
        paths = [p for p in paths if p.stem in set(args.only)]
    if not paths:
        print(f"run_trials: no trial in {args.folder}")
        return 2
    runs: List[TrialRun] = []
    for path in paths:
        out_dir = args.out / path.stem
        os.makedirs(out_dir, exist_ok=True)
        run = run_trial(path.resolve(), out_dir.resolve(), args.rtf, pickable)
        print(f"run_trials: {run.trial}: {run.score:g} / {run.achievable:g} in {run.wall_time_s:.0f} s", flush=True)
        runs.append(run)
    print(format_table(runs))
    return 0 if all(r.exit_code == 0 and r.score >= r.achievable for r in runs) else 1
