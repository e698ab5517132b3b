"""The duration model's calibration factors (pure): read, apply and fit them.

The seed paper (section 5.2) puts the simulation's action times back into the planning model
through "the final multiplication factor". Here there is one factor per action kind: the
planned duration is ``factor[kind] x estimate`` (the motion model's geometric estimate), and
the fit is ``new factor = old factor x sum(executed) / sum(planned)`` over the successful
actions of that kind, i.e. the factor that makes the planned total equal the executed total.

``config/duration_model.yaml``::

    factors: {ur_move: 1.05, ur_pick: 1.1, ur_place: 1.0, shippingbox_move: 1.0, ship_box: 1.0}
    samples: {ur_move: 9, ...}        # actions the fit used
    source: output/kpi.json           # where the executed durations came from
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Iterable, Mapping, Optional

import yaml

from agile_cell.actions.errors import ConfigError
from agile_cell.actions.kpi import ActionTiming, duration_ratios

ACTION_KINDS = ("ur_move", "ur_pick", "ur_place", "shippingbox_move", "ship_box")
MIN_FACTOR = 0.2
MAX_FACTOR = 5.0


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


def fit_duration_model(previous: DurationModel, timings: Iterable[ActionTiming],
                       source: str = "", min_samples: int = 1) -> DurationModel:
    """New factors from executed vs planned durations (kinds without samples keep theirs)."""
    ratios = duration_ratios(timings)
    factors = dict(previous.factors)
    samples = dict(previous.samples)
    for kind, stats in ratios.items():
        if kind not in ACTION_KINDS or stats["samples"] < min_samples:
            continue
        fitted = previous.factor(kind) * stats["ratio"]
        factors[kind] = min(MAX_FACTOR, max(MIN_FACTOR, fitted))
        samples[kind] = int(stats["samples"])
    return DurationModel(factors, samples, source)


def factors_from_kpi(report: Mapping[str, object]) -> Optional[DurationModel]:
    """The factors a kpi.json's plans were made with (None if it does not say)."""
    factors = report.get("duration_factors")
    if not isinstance(factors, dict) or not factors:
        return None
    return DurationModel({k: float(v) for k, v in factors.items() if k in ACTION_KINDS})


def timings_from_kpi(report: Mapping[str, object]) -> list:
    """The ``actions`` list of a kpi.json as ActionTiming values."""
    timings = []
    for entry in report.get("actions", []) or []:
        try:
            timings.append(ActionTiming(str(entry["action"]), str(entry.get("kind") or
                                                                  str(entry["action"]).strip("()").split()[0]),
                                        float(entry["planned_s"]),
                                        None if entry.get("executed_s") is None else float(entry["executed_s"]),
                                        bool(entry.get("succeeded", entry.get("executed_s") is not None))))
        except (KeyError, TypeError, ValueError, IndexError):
            continue
    return timings
