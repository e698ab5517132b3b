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
