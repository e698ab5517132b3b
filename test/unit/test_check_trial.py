"""The demo's pre-flight trial check: one line naming the file and the key, exit status 1."""
from pathlib import Path

from agile_cell.sim.check_trial import main

REPO = Path(__file__).resolve().parents[2]


def test_a_good_trial_passes(capsys):
    assert main([str(REPO / "config" / "trials" / "default.yaml")]) == 0
    assert capsys.readouterr().err == ""


def test_a_malformed_trial_names_the_file_and_the_key(capsys):
    bad = REPO / "test" / "data" / "gear" / "bad_trial.yaml"
    assert main([str(bad)]) == 1
    message = capsys.readouterr().err.strip()
    assert len(message.splitlines()) == 1
    assert str(bad) in message and "orders.order_0.products.p1.type" in message


def test_usage_without_a_file():
    assert main([]) == 2


def test_the_parts_are_listed_by_the_names_gear_gives_them(capsys):
    """The default trial's disks as GEAR names them (bin5's first), faulty ones marked."""
    assert main(["--parts", str(REPO / "config" / "trials" / "faulty_products.yaml")]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 15
    assert lines[0].split()[:3] == ["bin1", "disk_part_7", "disk_part"]
    faulty = [line.split()[:2] for line in lines if line.endswith("faulty")]
    assert faulty == [["bin2", "disk_part_14"], ["bin4", "disk_part_5"]]
