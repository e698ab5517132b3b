"""The shared ~param reader: each field's rule declared once, one error type naming parameter, value and rule."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import pytest

from agile_cell.params import ParamError, flag, integer, items, number, read_params, seconds, text


def getter(values):
    return lambda name, default=None: values.get(name, default)


@dataclass(frozen=True)
class Example:
    rate_hz: float = number(10.0, gt=0.0, le=100.0, param="rate")
    margin_s: float = seconds(1.0, positive=False)
    count: int = integer(3, ge=1)
    seed: Optional[int] = integer(None)
    on: bool = flag(True)
    mode: str = text("fast", choices=("fast", "slow"), lower=True)
    topic: str = text("default_topic", empty_is_default=True)
    required: str = text("x", non_empty=True)
    ids: Tuple[int, ...] = items((), of="integer")
    derived: int = 7                     # no rule: not a parameter


def test_defaults_are_the_dataclass_defaults():
    assert read_params(Example, getter({})) == Example()


def test_values_are_converted_as_launch_files_give_them():
    config = read_params(Example, getter({"~rate": "20", "~count": 4.0, "~seed": 5, "~on": "False", "~mode": " Slow ",
                                          "~topic": "  ", "~ids": [1, 2.0]}))
    assert (config.rate_hz, config.count, config.seed, config.on) == (20.0, 4, 5, False)
    assert (config.mode, config.topic, config.ids, config.derived) == ("slow", "default_topic", (1, 2), 7)


def test_overrides_replace_a_default():
    assert read_params(Example, getter({}), topic="other").topic == "other"


@pytest.mark.parametrize("param, value, rule", [
    ("~rate", float("nan"), "finite"), ("~rate", "nan", "finite"), ("~rate", math.inf, "finite"),
    ("~rate", -math.inf, "finite"), ("~rate", 0.0, "> 0"), ("~rate", 101, "<= 100"), ("~rate", "fast", "number"),
    ("~rate", True, "boolean"), ("~margin_s", -1.0, ">= 0"), ("~margin_s", 1e300, "<= 1e+06"),
    ("~count", 1.5, "whole"), ("~count", 0, ">= 1"), ("~count", None, "given"), ("~on", "yes", "true or false"),
    ("~mode", "medium", "one of fast, slow"), ("~required", "", "empty"), ("~required", 7, "string"),
    ("~ids", [1, "x"], "number"), ("~ids", "1 2", "list"),
])
def test_a_bad_value_names_the_parameter_the_value_and_the_rule(param, value, rule):
    with pytest.raises(ParamError) as caught:
        read_params(Example, getter({param: value}))
    assert caught.value.param.startswith(param) and rule in caught.value.rule
    assert str(caught.value).startswith(f"parameter {caught.value.param} = ") and "\n" not in str(caught.value)


def test_a_long_value_is_shortened_in_the_message():
    with pytest.raises(ParamError) as caught:
        read_params(Example, getter({"~mode": "m" * 5000}))
    assert len(str(caught.value)) < 200
