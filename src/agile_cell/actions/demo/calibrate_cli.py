"""Fit the planning model's duration factors to the durations the cell really takes.

The seed paper's "final multiplication factor" (section 5.2), one per action kind: each
factor becomes old factor x (sum of executed / sum of planned durations) over the successful
actions of that kind in one or more kpi.json files (written by the demo supervisor). Without
--kpi it runs the demo (scripts/run_demo.sh, no GUI, no plan picture) on --trial first, and
with --iterations N it repeats run + fit N times, each run planning with the latest factors.

  scripts/calibrate_durations --kpi output/kpi.json
  scripts/calibrate_durations --trial config/trials/default.yaml --iterations 2
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

from agile_cell.actions.demo.calibration import factors_from_kpi, fit_duration_model, timings_from_kpi
from agile_cell.actions.duration_model import DurationModel, load_duration_model
from agile_cell.actions.errors import ConfigError
from agile_cell.actions.demo.kpi import duration_ratios
from agile_cell.package_paths import PackageNotFound, package_file



def run_demo(trial: str, output_dir: str, real_time_factor: str) -> str:
    """Run the demo once; the path of its kpi.json (raises SystemExit if the run failed)."""
    root = package_file()
    script = os.path.join(root, "scripts", "run_demo.sh")
    if not os.path.isfile(script):
        sys.exit(f"calibrate_durations: {script} is absent (an installed package has no demo runner); "
                 f"pass --kpi from a demo run instead")
    command = [script, trial, output_dir, "0", "false", real_time_factor]
    print(f"calibrate_durations: running {' '.join(command)}", flush=True)
    result = subprocess.run(command, cwd=root, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT, check=False)
    path = os.path.join(output_dir, "kpi.json")
    if result.returncode != 0 or not os.path.isfile(path):
        sys.exit(f"calibrate_durations: the demo run failed (exit {result.returncode}); see {output_dir}")
    return path


def fit(model: DurationModel, kpi_paths, output: str) -> DurationModel:
    timings = []
    base = None
    for path in kpi_paths:
        with open(path, encoding="utf-8") as stream:
            report = json.load(stream)
        timings += timings_from_kpi(report)
        base = base or factors_from_kpi(report)
    if not timings:
        sys.exit("calibrate_durations: no executed actions in " + ", ".join(kpi_paths))
    base = base or model
    before = duration_ratios(timings)
    cwd = os.getcwd()
    sources = [os.path.relpath(p, cwd) if os.path.abspath(p).startswith(cwd + os.sep) else p for p in kpi_paths]
    fitted = fit_duration_model(base, timings, source=", ".join(sources))
    for kind, stats in before.items():
        print(f"  {kind:17s} executed/planned {stats['ratio']:.3f} over {stats['samples']:2d} actions "
              f"({100 * stats['within_10_percent']:.0f} % within 10 %): factor {base.factor(kind):.3f} -> "
              f"{fitted.factor(kind):.3f}")
    with open(output, "w", encoding="utf-8") as stream:
        stream.write(fitted.as_yaml())
    print(f"calibrate_durations: wrote {output}")
    return fitted


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--kpi", nargs="*", default=[], help="kpi.json file(s) to fit (default: run the demo)")
    parser.add_argument("--trial", default=None, help="default: the package's config/trials/default.yaml")
    parser.add_argument("--iterations", type=int, default=1, help="demo runs + fits (without --kpi)")
    parser.add_argument("--real-time-factor", default="1.0", help="of the calibration runs (default 1.0)")
    parser.add_argument("--output", default=None,
                        help="duration model to write (default: the package's config/duration_model.yaml)")
    args = parser.parse_args()
    try:
        args.trial = args.trial or package_file("config", "trials", "default.yaml")
        args.output = args.output or package_file("config", "duration_model.yaml")
    except PackageNotFound as error:
        print(f"calibrate_durations: {error}", file=sys.stderr)
        return 2
    try:
        model = load_duration_model(args.output)
    except ConfigError as error:
        print(f"calibrate_durations: {error}; starting from factors 1.0", file=sys.stderr)
        model = DurationModel()
    if args.kpi:
        fit(model, [os.path.abspath(p) for p in args.kpi], args.output)
        return 0
    work = tempfile.mkdtemp(prefix="agile_cell_calibration_")
    for iteration in range(max(1, args.iterations)):
        output_dir = os.path.join(work, f"run_{iteration}")
        model = fit(model, [run_demo(os.path.abspath(args.trial), output_dir, args.real_time_factor)], args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
