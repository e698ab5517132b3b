"""A node's ``~`` parameters read into its frozen config dataclass; each field declares its rule once.

No rospy: ``read_params(Config, get_param)`` takes any ``get_param(name, default)`` (``rospy.get_param``
in a node, a dict lookup in a test). A field is a parameter when it is declared with one of
:func:`number`, :func:`integer`, :func:`flag`, :func:`text` or :func:`items`; its dataclass default is
the parameter's default (written once) and its rule says what is accepted::

    @dataclass(frozen=True)
    class Config:
        kb_rate_hz: float = number(10.0, gt=0.0, le=1000.0, param="kb_rate")
        plan_type: str = text("esterel", choices=("esterel", "simple"), lower=True)

Every number must be finite (NaN and infinities are refused), integers must be whole, flags are
booleans (or the strings ``true``/``false``), and a value that breaks its rule raises
:class:`ParamError` naming the parameter, the value and the rule, on one line.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Callable, Dict, Optional, Sequence, Tuple, Type, TypeVar

GetParam = Callable[[str, Any], Any]
T = TypeVar("T")
RULE_KEY = "agile_cell.param"
#: The longest wait or period any node accepts (s): larger ones overflow threading and rospy timers.
MAX_SECONDS = 1.0e6
_SHOWN_CHARS = 60


class ParamError(ValueError):
    """A ``~`` parameter breaks its rule; ``param``, ``value`` and ``rule`` say which, what and why."""

    def __init__(self, param: str, value: Any, rule: str) -> None:
        self.param, self.value, self.rule = param, value, rule
        super().__init__(f"parameter {param} = {_shown(value)}: {rule}")


def _shown(value: Any) -> str:
    text = repr(value).replace("\n", "\\n")
    return text if len(text) <= _SHOWN_CHARS else text[:_SHOWN_CHARS - 3] + "..."


@dataclass(frozen=True)
class Rule:
    """What one parameter accepts (see the declaring functions)."""
    kind: str                               # "number", "integer", "flag", "text", "items"
    param: str = ""                         # the name without "~" ("" = the field's name)
    gt: Optional[float] = None
    ge: Optional[float] = None
    lt: Optional[float] = None
    le: Optional[float] = None
    optional: bool = False                  # None (or "") is accepted and kept as None
    choices: Tuple[str, ...] = ()
    non_empty: bool = False
    empty_is_default: bool = False
    lower: bool = False
    item_kind: str = "text"
    split: bool = False                     # items: a string is a comma/space-separated list
    then: Optional[Callable[[Any], Any]] = None
    hint: str = ""

    def describe_range(self) -> str:
        parts = []
        if self.gt is not None:
            parts.append(f"> {self.gt:g}")
        if self.ge is not None:
            parts.append(f">= {self.ge:g}")
        if self.lt is not None:
            parts.append(f"< {self.lt:g}")
        if self.le is not None:
            parts.append(f"<= {self.le:g}")
        return " and ".join(parts)


def _field(default: Any, rule: Rule) -> Any:
    return dataclasses.field(default=default, metadata={RULE_KEY: rule})


def number(default: Optional[float], *, gt: Optional[float] = None, ge: Optional[float] = None,
           lt: Optional[float] = None, le: Optional[float] = None, param: str = "", optional: bool = False,
           hint: str = "") -> Any:
    """A finite float parameter within the given bounds (``gt``/``lt`` exclusive, ``ge``/``le`` inclusive)."""
    return _field(default, Rule("number", param, gt, ge, lt, le, optional=optional or default is None, hint=hint))


def seconds(default: float, *, positive: bool = True, param: str = "", hint: str = "") -> Any:
    """A time in seconds: finite, > 0 (or >= 0 when not ``positive``) and at most MAX_SECONDS."""
    return number(default, gt=0.0 if positive else None, ge=None if positive else 0.0, le=MAX_SECONDS,
                  param=param, hint=hint)


def integer(default: Optional[int], *, gt: Optional[float] = None, ge: Optional[float] = None,
            lt: Optional[float] = None, le: Optional[float] = None, param: str = "", optional: bool = False,
            then: Optional[Callable[[Any], Any]] = None) -> Any:
    """A whole-number parameter (3 and 3.0 are 3; 1.5 is refused) within the given bounds."""
    return _field(default, Rule("integer", param, gt, ge, lt, le, optional=optional or default is None, then=then))


def flag(default: bool, *, param: str = "") -> Any:
    """A boolean parameter: True/False (or 1/0, or the strings true/false in any case)."""
    return _field(default, Rule("flag", param))


def text(default: str, *, param: str = "", choices: Sequence[str] = (), non_empty: bool = False,
         empty_is_default: bool = False, lower: bool = False, then: Optional[Callable[[str], str]] = None,
         hint: str = "") -> Any:
    """A string parameter, stripped (None reads as ""); ``empty_is_default``: "" gives the default."""
    return _field(default, Rule("text", param, choices=tuple(choices), non_empty=non_empty,
                                empty_is_default=empty_is_default, lower=lower, then=then, hint=hint))


def items(default: Tuple[Any, ...] = (), *, of: str = "text", param: str = "", split: bool = False,
          then: Optional[Callable[[Tuple[Any, ...]], Any]] = None) -> Any:
    """A list parameter read as a tuple of ``of`` ("text", "integer" or "number") items.

    ``split``: a string is also accepted, as a comma- or space-separated list of texts (launch files).
    """
    return _field(default, Rule("items", param, item_kind=of, then=then, split=split))


def rules_of(cls: type) -> Dict[str, Rule]:
    """Field name -> Rule for every parameter field of the dataclass ``cls``."""
    return {f.name: f.metadata[RULE_KEY] for f in dataclasses.fields(cls) if RULE_KEY in f.metadata}


def param_name(field_name: str, rule: Rule) -> str:
    """The private name ``~<param>`` of a field."""
    return "~" + (rule.param or field_name)


def params_of(node: str, get_param: GetParam) -> GetParam:
    """A ``get_param`` that reads the ``~`` parameters of another ``node`` (its namespace).

    A node that depends on a peer's settings reads them into the peer's own config with this, so a
    bad value is refused by the peer's rules in both nodes.
    """
    prefix = node.rstrip("/") + "/"

    def get(name: str, default: Any) -> Any:
        return get_param(prefix + name[1:] if name.startswith("~") else name, default)
    return get


def read_params(cls: Type[T], get_param: GetParam, **overrides: Any) -> T:
    """An instance of the frozen dataclass ``cls`` from its parameter fields; ``overrides`` replace defaults.

    Raises:
        ParamError: the first value that breaks its rule (parameters are read in field order).
    """
    values: Dict[str, Any] = {}
    for field in dataclasses.fields(cls):
        rule = field.metadata.get(RULE_KEY)
        if rule is None:
            continue
        default = overrides.get(field.name, field.default)
        values[field.name] = read_value(get_param, param_name(field.name, rule), default, rule)
    return cls(**values)


def read_value(get_param: GetParam, name: str, default: Any, rule: Rule) -> Any:
    """One parameter ``name`` read with ``get_param`` and checked against ``rule``.

    Raises:
        ParamError: the value breaks the rule.
    """
    raw = get_param(name, default)
    value = check_value(name, raw, default, rule)
    return rule.then(value) if rule.then is not None and value is not None else value


def check_value(name: str, raw: Any, default: Any, rule: Rule) -> Any:
    """``raw`` converted to the rule's kind, or ParamError."""
    if rule.kind == "flag":
        return _flag(name, raw)
    if rule.kind == "text":
        return _text(name, raw, default, rule)
    if rule.kind == "items":
        return _items(name, raw, rule)
    if raw is None or (isinstance(raw, str) and not raw.strip()):
        if rule.optional:
            return None
        raise ParamError(name, raw, "must be given (a number)")
    value = _integer(name, raw) if rule.kind == "integer" else _number(name, raw)
    _check_range(name, value, rule)
    return value


def _fail(name: str, value: Any, rule: Rule, why: str) -> ParamError:
    return ParamError(name, value, why + (f" [hint: {rule.hint}]" if rule.hint else ""))


def _number(name: str, raw: Any) -> float:
    if isinstance(raw, bool):
        raise ParamError(name, raw, "must be a number, not a boolean")
    try:
        value = float(raw)
    except (TypeError, ValueError, OverflowError):
        raise ParamError(name, raw, "must be a number") from None
    if not math.isfinite(value):
        raise ParamError(name, raw, "must be finite")
    return value


def _integer(name: str, raw: Any) -> int:
    value = _number(name, raw)
    if not value.is_integer():
        raise ParamError(name, raw, "must be a whole number")
    return int(value)


def _check_range(name: str, value: float, rule: Rule) -> None:
    ok = ((rule.gt is None or value > rule.gt) and (rule.ge is None or value >= rule.ge)
          and (rule.lt is None or value < rule.lt) and (rule.le is None or value <= rule.le))
    if not ok:
        raise _fail(name, value, rule, "must be " + rule.describe_range())


def _flag(name: str, raw: Any) -> bool:
    if isinstance(raw, bool):
        return raw
    if isinstance(raw, int) and raw in (0, 1):
        return bool(raw)
    if isinstance(raw, str) and raw.strip().lower() in ("true", "false", "1", "0"):
        return raw.strip().lower() in ("true", "1")
    raise ParamError(name, raw, "must be true or false")


def _text(name: str, raw: Any, default: Any, rule: Rule) -> str:
    if raw is None:
        raw = ""
    if not isinstance(raw, str):
        raise ParamError(name, raw, "must be a string")
    value = raw.strip()
    if not value and rule.empty_is_default:
        value = str(default or "").strip()
    if rule.lower:
        value = value.lower()
    if rule.non_empty and not value:
        raise _fail(name, raw, rule, "is required (must not be empty)")
    if rule.choices and value not in rule.choices:
        raise _fail(name, raw, rule, "must be one of " + ", ".join(rule.choices))
    return value


def _items(name: str, raw: Any, rule: Rule) -> Tuple[Any, ...]:
    if raw is None or raw == "":
        return ()
    if rule.split and isinstance(raw, str):
        raw = raw.replace(",", " ").split()
    if not isinstance(raw, (list, tuple)):
        raise ParamError(name, raw, f"must be a list of {rule.item_kind} values")
    if rule.item_kind == "integer":
        return tuple(_integer(f"{name}[{i}]", v) for i, v in enumerate(raw))
    if rule.item_kind == "number":
        return tuple(_number(f"{name}[{i}]", v) for i, v in enumerate(raw))
    if not all(isinstance(v, str) for v in raw):
        raise ParamError(name, raw, "must be a list of strings")
    return tuple(raw)
