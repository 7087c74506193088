"""The rule registry: every rule mgfe reports, one module per family (ruff style).

Each family module declares its rules as `Rule` constants named after the rule
(`UNDEFINED_VERTEX = Rule("MG201", "undefined-vertex", ...)`), with the code, name, default
severity, summary, explanation and bad/good examples together, and beside each its check: the
function that decides whether what a stage found is a finding and words it. The stages
(parser, checker, geometry, linter) read the scene and call the checks with the facts, through
the narrow protocol of `host` (a `Reporter`, or an `Issue` they place); no other module names
a rule. A code is declared in exactly one module, only that module reports it (tests say so),
and `mgfe-lint --explain CODE` names it.

`load()` imports every family; an import error propagates, so a broken module can never
drop its rules from the catalogue silently. `RETIRED` lists codes that were merged into
another rule (one defect, one code): they are still accepted in configurations and
suppressions, and `--explain` says where they went.
"""

from __future__ import annotations

import importlib

from mgfe_lsp.diagnostics import RULES, Rule

__all__ = ["FAMILIES", "ORIGIN", "RETIRED", "load"]

#: Family modules, by code family (MG1xx syntax ... MG8xx the linter's own).
FAMILIES = (
    "syntax", "references", "values", "includes", "media", "animation", "geometry",
    "portability", "suppressions",
)  # fmt: skip
#: Rule code -> the module that declares it (filled by `load`).
ORIGIN: dict[str, str] = {}
#: Retired code -> (the code that reports the defect now, why). Geometry used to give these
#: defects codes of its own; the checker already reported them, so in a lint they never fired.
RETIRED: dict[str, tuple[str, str]] = {
    "MG602": ("MG317", "a zero radius or length is a degenerate primitive (a flat `rectprism`: "
                       "MG513)"),
    "MG604": ("MG317", "coincident cylinder or cone ends make a degenerate primitive"),
    "MG605": ("MG317", "cone radii of opposite signs make a degenerate primitive"),
    "MG606": ("MG317", "torus radii in the wrong order make a degenerate primitive"),
    "MG607": ("MG318", "one rule reports a ring or torus centre without a normal"),
    "MG608": ("MG317", "ring radii in the wrong order make a degenerate primitive"),
    "MG618": ("MG513", "one rule reports `rectprism` corners in the wrong order"),
}  # fmt: skip


def load() -> dict[str, Rule]:
    """Import every family module once and return the registry (code -> rule)."""
    if not ORIGIN:
        for family in FAMILIES:
            name = f"{__name__}.{family}"
            module = importlib.import_module(name)
            for value in vars(module).values():
                if isinstance(value, Rule):
                    ORIGIN.setdefault(value.code, name)
    return RULES
