"""Canonical spelling of MGF numbers (opt-in): same value, fewer surprises."""

from __future__ import annotations

import re
from decimal import Decimal, InvalidOperation

_FLOAT = re.compile(r"([+-]?)([0-9]*)(?:\.([0-9]*))?(?:[eE]([+-]?)([0-9]+))?\Z")


def normalize_number(word: str) -> str:
    """`.5` -> `0.5`, `1.` -> `1`, `+5` -> `5`, `1E+03` -> `1e3`, `0.500` -> `0.5`.

    Returns `word` unchanged when it is not an mgflib number or when the rewrite would not be
    the exact same decimal value (checked, not assumed). The sign of a zero is kept.
    """
    m = _FLOAT.match(word)
    if m is None or not (m.group(2) or m.group(3)):
        return word
    sign, ipart, fpart, esign, epart = m.groups()
    ipart = ipart.lstrip("0") or "0"
    fpart = (fpart or "").rstrip("0")
    out = ("-" if sign == "-" else "") + ipart + ("." + fpart if fpart else "")
    if epart is not None:
        exp = epart.lstrip("0")
        if exp:
            out += "e" + ("-" if esign == "-" else "") + exp
    return out if same_value(word, out) else word


def same_value(a: str, b: str) -> bool:
    """Exact decimal equality, including the sign of zero (`-0` stays `-0`)."""
    try:
        da, db = Decimal(a), Decimal(b)
    except InvalidOperation:
        return False
    return da == db and da.is_signed() == db.is_signed()
