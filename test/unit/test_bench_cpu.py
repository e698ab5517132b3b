"""bench_sim's CPU accounting: what its timed phase's CPU line is read from."""
import os
import subprocess
import sys
import time

from agile_cell.gear.bench import process_cpu_s

BUSY_CHILD = "import time\nt = time.process_time()\nwhile time.process_time() - t < 0.3: pass\ninput()"


def test_a_busy_process_has_cpu_time_and_an_ended_one_none():
    child = subprocess.Popen([sys.executable, "-c", BUSY_CHILD], stdin=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 30.0          # until it has burnt its 0.3 CPU-s
        while process_cpu_s(child.pid) < 0.25 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert process_cpu_s(child.pid) >= 0.25
    finally:
        child.communicate(b"\n", timeout=30)
    assert process_cpu_s(child.pid) == 0.0
    assert process_cpu_s(os.getpid()) > 0.0
