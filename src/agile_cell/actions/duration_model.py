"""The duration model: one factor per action kind (planned = factor x geometric estimate), read
from ``config/duration_model.yaml`` (pure). Fitting new factors is :mod:`agile_cell.actions.demo.calibration`'s.

``config/duration_model.yaml``::

    factors: {ur_move: 1.05, ur_pick: 1.1, ur_place: 1.0, shippingbox_move: 1.0, ship_box: 1.0,
              ur_take_out: 1.0, ur_discard: 1.0, qc_check: 1.0}   # missing kinds: 1.0
    samples: {ur_move: 9, ...}        # actions the fit used
    source: output/kpi.json           # where the executed durations came from
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Mapping, Optional

import yaml

from agile_cell.actions.errors import ConfigError

ACTION_KINDS = ("ur_move", "ur_pick", "ur_place", "shippingbox_move", "ship_box", "ur_take_out", "ur_discard",
                "qc_check")
#: Operators timed by another kind's factor: ur_clear_slot is a take-out (the same motion and duration).
KIND_OF_OPERATOR = {"ur_clear_slot": "ur_take_out"}
MIN_FACTOR = 0.2
MAX_FACTOR = 5.0


def duration_kind(operator: str) -> str:
    """The action kind whose factor times ``operator`` (the operator itself, or its KIND_OF_OPERATOR)."""
    return KIND_OF_OPERATOR.get(operator, operator)


@dataclass(frozen=True)
class DurationModel:
    """Factor per action kind (1.0 when not calibrated)."""

    factors: Mapping[str, float] = field(default_factory=dict)
    samples: Mapping[str, int] = field(default_factory=dict)
    source: str = ""

    def factor(self, kind: str) -> float:
        """The factor of ``kind`` (1.0 if unknown)."""
        return float(self.factors.get(kind, 1.0))

    def as_yaml(self) -> str:
        data = {"factors": {k: round(float(self.factors.get(k, 1.0)), 4) for k in ACTION_KINDS},
                "samples": {k: int(self.samples.get(k, 0)) for k in ACTION_KINDS},
                "source": self.source}
        header = ("# Duration factors of the planning model (planned = factor x geometric estimate),\n"
                  "# written by scripts/calibrate_durations from executed action durations.\n")
        return header + yaml.safe_dump(data, sort_keys=False)


def load_duration_model(path: Optional[str]) -> DurationModel:
    """Read ``path`` (missing or empty path: all factors 1.0).

    Raises:
        ConfigError: the file is not valid YAML or has a bad factor.
    """
    if not path:
        return DurationModel()
    try:
        with open(path, encoding="utf-8") as stream:
            data = yaml.safe_load(stream) or {}
    except FileNotFoundError:
        return DurationModel()
    except (OSError, yaml.YAMLError) as error:
        raise ConfigError(f"{path}: cannot read the duration model: {error}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: the duration model must be a mapping with 'factors'")
    factors = data.get("factors", {}) or {}
    if not isinstance(factors, dict):
        raise ConfigError(f"{path}: 'factors' must map action kinds to numbers")
    checked: Dict[str, float] = {}
    for kind, value in factors.items():
        if kind not in ACTION_KINDS:
            raise ConfigError(f"{path}: unknown action kind '{kind}' (known: {', '.join(ACTION_KINDS)})")
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ConfigError(f"{path}: factors.{kind} must be a number, not {value!r}") from None
        if not MIN_FACTOR <= number <= MAX_FACTOR:
            raise ConfigError(f"{path}: factors.{kind} = {number} is outside [{MIN_FACTOR}, {MAX_FACTOR}]")
        checked[kind] = number
    samples = data.get("samples", {}) or {}
    return DurationModel(checked, {k: int(v) for k, v in samples.items() if k in ACTION_KINDS},
                         str(data.get("source", "")))
