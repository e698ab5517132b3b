#!/usr/bin/env python3
"""A stand-in planner for the planner-runner tests: replays captured LPG-td runs, or misbehaves.

LPG-like arguments (-o, -f, -n, -cputime, -seed, -out) are accepted. Behaviour options:
  --replay [SEED=]DIR  replay test/data/lpg_outputs/DIR: print its stdout.txt and, at each
                       "Plan file:" line, write the matching plan file under -out first (the
                       output path replaces LPG's); ends like the capture (exit status / SIGSEGV).
                       With SEED=, only used when -seed SEED is given (several may be passed).
  --popf FILE          print FILE (POPF-style log with plan blocks) to stdout.
  --delay-s X          sleep X seconds before each solution (and each POPF block).
  --hang               sleep forever at the end; --ignore-term also ignores SIGTERM.
  --spawn-child FILE   start a sleeping child process first and write its pid to FILE.
  --print-argv         print "ARGV: <json list>" first.
"""
import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time


def parse_args(argv):
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("-o")
    parser.add_argument("-f")
    parser.add_argument("-n")
    parser.add_argument("-cputime")
    parser.add_argument("-seed")
    parser.add_argument("-out")
    parser.add_argument("--replay", action="append", default=[])
    parser.add_argument("--popf")
    parser.add_argument("--delay-s", type=float, default=0.0)
    parser.add_argument("--hang", action="store_true")
    parser.add_argument("--ignore-term", action="store_true")
    parser.add_argument("--spawn-child")
    parser.add_argument("--print-argv", action="store_true")
    args, _ = parser.parse_known_args(argv)
    return args


def replay_dir(args):
    chosen = None
    for item in args.replay:
        if "=" in item:
            seed, folder = item.split("=", 1)
            if args.seed == seed:
                chosen = folder
        elif chosen is None:
            chosen = item
    return chosen


def replay(folder, out, delay_s):
    exit_status = 0
    with open(os.path.join(folder, "command.txt")) as handle:
        match = re.search(r"exit status (\d+)", handle.read())
        if match:
            exit_status = int(match.group(1))
    with open(os.path.join(folder, "stdout.txt"), errors="replace") as handle:
        lines = handle.read().splitlines()
    for line in lines:
        if line.startswith("Solution number:") or line.startswith("Solution found:"):
            time.sleep(delay_s)
        announced = re.search(r"Plan file:\s*(\S+)", line)
        if announced and out:
            name = os.path.basename(announced.group(1))
            for source, target in ((name, out + name[len("plan"):]), ("plan", out), ("plan.SOL", out + ".SOL")):
                if os.path.isfile(os.path.join(folder, source)):
                    shutil.copyfile(os.path.join(folder, source), target)
            line = line.replace(announced.group(1), out + name[len("plan"):])
        print(line, flush=True)
    for name in sorted(os.listdir(folder)):  # files LPG wrote without announcing them
        if out and name.startswith("plan") and not os.path.exists(out + name[len("plan"):]):
            shutil.copyfile(os.path.join(folder, name), out + name[len("plan"):])
    if exit_status == 139:
        os.kill(os.getpid(), signal.SIGSEGV)
    return exit_status


def main(argv):
    args = parse_args(argv)
    if args.print_argv:
        print("ARGV: " + json.dumps(argv), flush=True)
    if args.spawn_child:
        child = subprocess.Popen([sys.executable, "-c", "import time\nwhile True: time.sleep(1)"])
        with open(args.spawn_child, "w") as handle:
            handle.write(str(child.pid))
    if args.ignore_term:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
    status = 0
    folder = replay_dir(args)
    if folder:
        status = replay(folder, args.out, args.delay_s)
    if args.popf:
        with open(args.popf) as handle:
            for line in handle.read().splitlines():
                if line.startswith("; Plan found"):
                    time.sleep(args.delay_s)
                print(line, flush=True)
    if args.hang:
        while True:
            time.sleep(1)
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
