"""Safe arithmetic for trial values such as ``'pi/2'`` or ``'-pi'`` (ARIAC evaluated them with
``eval``; this parser knows numbers, ``pi``, ``+ - * /``, unary signs and parentheses, nothing else)."""
from __future__ import annotations

import math
import re
from typing import List, Optional

_TOKEN_RE = re.compile(
    r"\s*(?:(?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|(?P<name>[A-Za-z_]\w*)|(?P<op>[-+*/()]))")
_CONSTANTS = {"pi": math.pi}


def evaluate_expression(text: str) -> float:
    """Value of an arithmetic string: numbers, ``pi``, ``+ - * /``, unary signs, parentheses.

    Raises ValueError on anything else (no eval)."""
    tokens = _tokenize(text)
    parser = _ExpressionParser(tokens)
    value = parser.parse_sum()
    if parser.position != len(tokens):
        raise ValueError(f"unexpected '{tokens[parser.position]}' in {text!r}")
    if not math.isfinite(value):
        raise ValueError(f"{text!r} is not finite")
    return value


def _tokenize(text: str) -> List[str]:
    tokens: List[str] = []
    position = 0
    stripped_end = len(text.rstrip())
    while position < stripped_end:
        match = _TOKEN_RE.match(text, position)
        if match is None or match.end() == position:
            raise ValueError(f"unexpected character {text[position:].strip()[:1]!r} in {text!r}")
        token = match.group("number") or match.group("name") or match.group("op")
        if match.group("name") and token not in _CONSTANTS:
            raise ValueError(f"unknown name '{token}' in {text!r} (only 'pi' is known)")
        tokens.append(token)
        position = match.end()
    if not tokens:
        raise ValueError("empty expression")
    return tokens


class _ExpressionParser:
    """Recursive descent: sum := product (('+'|'-') product)*; product := unary (('*'|'/') unary)*;
    unary := ('+'|'-') unary | atom; atom := number | pi | '(' sum ')'."""

    def __init__(self, tokens: List[str]) -> None:
        self.tokens = tokens
        self.position = 0

    def _peek(self) -> Optional[str]:
        return self.tokens[self.position] if self.position < len(self.tokens) else None

    def _take(self) -> str:
        token = self._peek()
        if token is None:
            raise ValueError("expression ends too early")
        self.position += 1
        return token

    def parse_sum(self) -> float:
        value = self.parse_product()
        while self._peek() in ("+", "-"):
            operator = self._take()
            operand = self.parse_product()
            value = value + operand if operator == "+" else value - operand
        return value

    def parse_product(self) -> float:
        value = self.parse_unary()
        while self._peek() in ("*", "/"):
            operator = self._take()
            operand = self.parse_unary()
            if operator == "*":
                value *= operand
            elif operand == 0.0:
                raise ValueError("division by zero")
            else:
                value /= operand
        return value

    def parse_unary(self) -> float:
        if self._peek() in ("+", "-"):
            sign = -1.0 if self._take() == "-" else 1.0
            return sign * self.parse_unary()
        return self.parse_atom()

    def parse_atom(self) -> float:
        token = self._take()
        if token == "(":
            value = self.parse_sum()
            if self._take() != ")":
                raise ValueError("missing ')'")
            return value
        if token in _CONSTANTS:
            return _CONSTANTS[token]
        if token in ("+", "-", "*", "/", ")"):
            raise ValueError(f"unexpected '{token}'")
        return float(token)
