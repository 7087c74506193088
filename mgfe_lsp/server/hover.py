"""textDocument/hover: entity docs, argument docs, a name's definition, a rule's catalogue entry
on a code inside `# mgfe: ignore[...]`."""

from __future__ import annotations

import os

from lsprotocol import types

from mgfe_lsp.entities import Entity
from mgfe_lsp.lint import suppress
from mgfe_lsp.lint.catalogue import load_rules
from mgfe_lsp.semantics.checker import Definition
from mgfe_lsp.server import query
from mgfe_lsp.server.documents import Analysis
from mgfe_lsp.syntax.tree import Kind


def entity_doc(e: Entity) -> str:
    parts = [f"```mgf\n{e.usage()}\n```", e.summary]
    if e.notes:
        parts.append(e.notes)
    if e.dialect == "mgfe":
        parts.append("*MGFE 1.0 only.*")
    return "\n\n".join(parts)


def rule_doc(code: str) -> str | None:
    rules = load_rules()
    if code in rules:
        return rules[code].doc()
    matching = sorted(c for c in rules if c.startswith(code))
    if not matching:
        return None
    return "\n".join(f"- **{c}** `{rules[c].name}`: {rules[c].summary}" for c in matching)


def definition_line(d: Definition, here: str) -> str:
    first = d.node.text.splitlines()[0] if d.node.text else ""
    line = d.node.line + 1
    where = f"line {line}" if d.path == here else f"{os.path.basename(d.path)}:{line}"
    return f"```mgf\n{first.strip()}\n```\ndefined at {where}"


def hover(analysis: Analysis, path: str, pos: types.Position) -> types.Hover | None:
    parse = analysis.parse(path)
    if parse is None:
        return None
    offset = analysis.offset(path, pos)
    cur = query.at(parse, offset)
    node = cur.node
    if node is None:
        return None
    text: str | None = None
    span: tuple[int, int] | None = None
    if node.kind is Kind.COMMENT:
        for item in suppress.scan(parse, path).items:
            for t in item.tokens:
                if t.start <= offset <= t.end:
                    text, span = rule_doc(t.code), (t.start, t.end)
    elif cur.word is not None and cur.entity is not None:
        span = (cur.word.start, cur.word.end)
        if cur.index == 0:
            text = entity_doc(cur.entity)
        elif cur.arg is not None:
            a = cur.arg
            text = f"**{a.name}** of `{cur.entity.keyword}`" + (f": {a.doc}" if a.doc else "")
            if a.bounds:
                text += f" (range {a.bounds})"
            d = analysis.definitions(path, cur.space).get(cur.word.text)
            if d is not None:
                text += "\n\n" + definition_line(d, path)
    if not text or span is None:
        return None
    return types.Hover(
        contents=types.MarkupContent(kind=types.MarkupKind.Markdown, value=text),
        range=analysis.range(path, *span),
    )
