"""Write the extension's TextMate grammars and snippets from the entity table.

The keywords of each dialect, the transform flags and the enumerated values come from
`mgfe_lsp/entities.py`, so the highlighting cannot drift from what the checker accepts.
`tests/vscode/test_generated.py` fails when the committed files differ from this script's output.

    python3 vscode-extension/scripts/generate.py          # rewrite the files
    python3 vscode-extension/scripts/generate.py --check  # exit 1 if they are out of date
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
EXT = HERE.parent
sys.path.insert(0, str(EXT.parent))

from mgfe_lsp.entities import ENTITIES, ENUMS, XF_FLAGS, Entity  # noqa: E402

#: A word ends at a blank, at a continuation backslash before the line end, or at the line end.
END = r"(?=[ \t\f\v]|\\$|$)"
START = r"(?<=^|[ \t\f\v])"
NUMBER = r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
#: Transform flags are read on these lines.
XFORM_KEYWORDS = ("xf", "i", "ies")
PATH_KEYWORDS = {k for k, e in ENTITIES.items() for f in e.forms if f and f[0].kind == "path"}


def _alt(words: list[str]) -> str:
    return "|".join(re.escape(w) for w in sorted(words, key=lambda w: (-len(w), w)))


def _scope(e: Entity, dialect: str) -> str:
    if e.context:
        return f"storage.type.{e.context}.{dialect}"
    if e.geometry:
        return f"keyword.other.geometry.{dialect}"
    if e.keyword in ("o", "xf"):
        return f"keyword.control.{'object' if e.keyword == 'o' else 'transform'}.{dialect}"
    if e.keyword in ("i", "ies"):
        return f"keyword.control.import.{dialect}"
    return f"support.function.{e.category}.{dialect}"


def grammar(dialect: str) -> dict:
    mgfe = dialect == "mgfe"
    entities = {
        k: e
        for k, e in ENTITIES.items()
        if k not in ("#", "{", "}") and (mgfe or e.dialect == "mgf")
    }
    by_scope: dict[str, list[str]] = {}
    for k, e in entities.items():
        if k in XFORM_KEYWORDS:
            continue  # read by the transform pattern
        by_scope.setdefault(_scope(e, dialect), []).append(k)
    enums = sorted({v for vals in ENUMS.values() for v in vals}) if mgfe else []
    contexts = sorted(k for k, e in entities.items() if e.context)
    # A logical line ends at a line end without a backslash before it (the tokenizer sees each
    # line with its \n: the position after the \n must not end it).
    continued = r"(?<![\\\n])$"

    patterns: list[dict] = [{"include": "#comment"}]
    if mgfe:
        patterns.insert(0, {"include": "#block-comment"})
    patterns += [
        {
            # `v name =` / `m name = template`: the defined name.
            "begin": rf"^[ \t\f\v]*({_alt(contexts)})[ \t\f\v]+([^ \t\f\v\n]+)[ \t\f\v]+(=){END}",
            "beginCaptures": {
                "1": {"name": f"storage.type.context.{dialect}"},
                "2": {"name": f"entity.name.type.{dialect}"},
                "3": {"name": f"keyword.operator.assignment.{dialect}"},
            },
            "end": continued,
            "name": f"meta.definition.{dialect}",
            "patterns": [{"include": "#arguments"}],
        },
        {
            "begin": rf"^[ \t\f\v]*({_alt(list(XFORM_KEYWORDS))}){END}",
            "beginCaptures": {"1": {"name": f"keyword.control.transform.{dialect}"}},
            "end": continued,
            "name": f"meta.transform.{dialect}",
            "patterns": [
                {"include": "#continuation"},
                {"include": "#flag"},
                {"include": "#number"},
                {
                    "match": rf"{START}(?!-)[^ \t\f\v\n]+{END}",
                    "name": f"string.unquoted.path.{dialect}",
                },
            ],
        },
    ]
    file_keywords = sorted(PATH_KEYWORDS & set(entities) - set(XFORM_KEYWORDS))
    if file_keywords:
        patterns.append(
            {
                "begin": rf"^[ \t\f\v]*({_alt(file_keywords)}){END}",
                "beginCaptures": {"1": {"name": f"support.function.file.{dialect}"}},
                "end": continued,
                "name": f"meta.file.{dialect}",
                "patterns": [
                    {"include": "#continuation"},
                    {"include": "#number"},
                    {
                        "match": rf"{START}[^ \t\f\v\n]+{END}",
                        "name": f"string.unquoted.path.{dialect}",
                    },
                ],
            }
        )
    for scope in sorted(by_scope):
        patterns.append(
            {
                "begin": rf"^[ \t\f\v]*({_alt(by_scope[scope])}){END}",
                "beginCaptures": {"1": {"name": scope}},
                "end": continued,
                "name": f"meta.entity.{dialect}",
                "patterns": [{"include": "#arguments"}],
            }
        )
    patterns.append(
        {
            # Any other first word is not a keyword of this dialect.
            "begin": r"^[ \t\f\v]*([^ \t\f\v\\\n]+)",
            "beginCaptures": {"1": {"name": f"invalid.illegal.unknown-entity.{dialect}"}},
            "end": continued,
            "patterns": [{"include": "#arguments"}],
        }
    )
    repository: dict[str, dict] = {
        "comment": {
            "begin": r"^[ \t\f\v]*(#)(?=[ \t\f\v]|\\$|$)",
            "beginCaptures": {"1": {"name": f"punctuation.definition.comment.{dialect}"}},
            "end": continued,
            "name": f"comment.line.number-sign.{dialect}",
        },
        "continuation": {
            "patterns": [
                {
                    # A backslash with blanks after it does not continue the line (MG105).
                    "match": r"\\[ \t\f\v]+$",
                    "name": f"invalid.illegal.continuation-trailing-space.{dialect}",
                },
                {"match": r"\\$", "name": f"constant.character.escape.continuation.{dialect}"},
            ]
        },
        "number": {
            "match": rf"{START}{NUMBER}{END}",
            "name": f"constant.numeric.{dialect}",
        },
        "flag": {
            "match": rf"{START}({_alt(list(XF_FLAGS))}){END}",
            "name": f"keyword.operator.transform.{dialect}",
        },
        "arguments": {
            "patterns": [
                {"include": "#continuation"},
                {"include": "#number"},
                {"match": rf"{START}={END}", "name": f"keyword.operator.assignment.{dialect}"},
                *(
                    [
                        {
                            "match": rf"{START}({_alt(enums)}){END}",
                            "name": f"constant.language.{dialect}",
                        }
                    ]
                    if enums
                    else []
                ),
                {
                    "match": rf"{START}-[^ \t\f\v\n]*{END}",
                    "name": f"punctuation.separator.hole.{dialect}",
                },
                {
                    "match": rf"{START}[^ \t\f\v\\\n]+{END}",
                    "name": f"variable.other.name.{dialect}",
                },
            ]
        },
    }
    if mgfe:
        repository["block-comment"] = {
            # `{` as a line's first word opens a block; the first later line whose first word
            # is `}` closes it, with the rest of that line (blocks do not nest).
            "begin": r"^[ \t\f\v]*(\{)(?=[ \t\f\v]|$)",
            "beginCaptures": {"1": {"name": f"punctuation.definition.comment.begin.{dialect}"}},
            "end": r"^[ \t\f\v]*(\})(?=[ \t\f\v]|$).*$",
            "endCaptures": {"1": {"name": f"punctuation.definition.comment.end.{dialect}"}},
            "name": f"comment.block.{dialect}",
        }
    return {
        "$schema": "https://raw.githubusercontent.com/martinring/tmlanguage/master/tmlanguage.json",
        "name": dialect.upper(),
        "scopeName": f"source.{dialect}",
        "comment": "Generated by vscode-extension/scripts/generate.py from mgfe_lsp/entities.py",
        "fileTypes": [dialect],
        "patterns": patterns,
        "repository": repository,
    }


#: The fields a new context's snippet fills in, in order.
CONTEXT_FIELDS = {
    "v": ["p", "n"],
    "m": ["c", "rd"],
    "c": ["cxy"],
    "cam": ["eye", "center", "up", "view"],
    "phf": ["type", "k"],
    "mpm": ["albedo", "kt"],
    "curve": ["deg", "knt", "cvs"],
    "pcurve": ["in", "out", "cvs"],
}
FIELD_DEFAULTS = {
    "p": "0 0 0",
    "n": "0 0 1",
    "rd": "0.5",
    "cxy": "0.333 0.333",
    "eye": "0 -10 2",
    "center": "0 0 0",
    "up": "0 0 1",
    "view": "45 45",
    "type": "Isotropic",
    "k": "0",
    "albedo": "0.5",
    "kt": "1",
    "deg": "3",
    "in": "PRE_CONSTANT",
    "out": "POST_CONSTANT",
}


def _placeholders(words: list[str], start: int) -> tuple[str, int]:
    out = []
    for w in words:
        out.append(f"${{{start}:{w}}}")
        start += 1
    return " ".join(out), start


def snippets(dialect: str) -> dict:
    mgfe = dialect == "mgfe"
    result: dict[str, dict] = {}
    for k, e in ENTITIES.items():
        if not (mgfe or e.dialect == "mgf"):
            continue
        if e.context and k in CONTEXT_FIELDS:
            body = [f"{k} ${{1:name}} ="]
            n = 2
            for f in CONTEXT_FIELDS[k]:
                fe = ENTITIES[f]
                if f == "c" and fe.context:
                    body.append("\tc")
                    continue
                default = FIELD_DEFAULTS.get(f)
                words = default.split() if default else [a.name for a in fe.forms[0]]
                args, n = _placeholders(words, n)
                body.append(f"\t{f} {args}".rstrip())
            body.append("$0")
            result[f"{k} context"] = {
                "prefix": k,
                "body": body,
                "description": f"New named {e.context} context: {e.summary}",
            }
        elif e.geometry:
            form = e.forms[0]
            args, _ = _placeholders([a.name for a in form if a.repeat == "1"], 1)
            result[f"{k} solid"] = {
                "prefix": k,
                "body": [f"{k} {args}".rstrip() + "$0"],
                "description": e.summary,
            }
    result["o object"] = {
        "prefix": "o",
        "body": ["o ${1:name}", "\t$0", "o"],
        "description": "Object group (o name ... o)",
    }
    result["xf transform"] = {
        "prefix": "xf",
        "body": ["xf ${1:-t 0 0 0}", "\t$0", "xf"],
        "description": "Transform block (xf flags ... xf)",
    }
    return result


def outputs() -> dict[Path, str]:
    files = {}
    for d in ("mgf", "mgfe"):
        files[EXT / "syntaxes" / f"{d}.tmLanguage.json"] = json.dumps(grammar(d), indent=2) + "\n"
        files[EXT / "snippets" / f"{d}.code-snippets"] = json.dumps(snippets(d), indent=2) + "\n"
    return files


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if a file is out of date")
    args = ap.parse_args(argv)
    stale = []
    for path, text in outputs().items():
        if path.exists() and path.read_text(encoding="utf-8") == text:
            continue
        stale.append(path)
        if not args.check:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8")
    for path in stale:
        print(f"{'out of date' if args.check else 'wrote'}: {path.relative_to(EXT.parent)}")
    return 1 if (args.check and stale) else 0


if __name__ == "__main__":
    sys.exit(main())
