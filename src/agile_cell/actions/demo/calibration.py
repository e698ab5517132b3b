"""Calibration of the duration model (:mod:`agile_cell.actions.duration_model`, pure): new factors
from the executed durations of a kpi.json.

The seed paper (section 5.2) puts the simulation's action times back into the planning model
through "the final multiplication factor". Here there is one factor per action kind: the
planned duration is ``factor[kind] x estimate`` (the motion model's geometric estimate), and
the fit is ``new factor = old factor x sum(executed) / sum(planned)`` over the successful
actions of that kind, i.e. the factor that makes the planned total equal the executed total.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Iterable, Mapping, Optional

from agile_cell.actions.demo.kpi import ActionTiming, duration_ratios
from agile_cell.actions.duration_model import ACTION_KINDS, MAX_FACTOR, MIN_FACTOR, DurationModel, duration_kind

def fit_duration_model(previous: DurationModel, timings: Iterable[ActionTiming],
                       source: str = "", min_samples: int = 1) -> DurationModel:
    """New factors from executed vs planned durations (kinds without samples keep theirs; an
    operator timed by another kind's factor, e.g. ur_clear_slot, counts for that kind)."""
    ratios = duration_ratios(replace(t, kind=duration_kind(t.kind)) for t in timings)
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
