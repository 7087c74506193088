"""textDocument/hover: entity docs, argument docs, a name's definition, a rule's catalogue entry
on a code inside `# mgfe: ignore[...]`."""

from __future__ import annotations

import os

from lsprotocol import types

from mgfe_lsp.entities import Entity
from mgfe_lsp.lint import suppress
from mgfe_lsp.lint.catalogue import load_rules
from mgfe_lsp.server import names, query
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


def where(path: str, line: int, here: str) -> str:
    return f"line {line + 1}" if path == here else f"{os.path.basename(path)}:{line + 1}"


def definition_line(site: names.Site, here: str) -> str:
    first = site.node.text.splitlines()[0] if site.node.text else ""
    return f"```mgf\n{first.strip()}\n```\ndefined at {where(site.path, site.node.line, here)}"


def name_doc(ix: names.NameIndex, occ: names.Occurrence, here: str) -> str:
    """What a name word means: the definition in force there, or a definition's uses."""
    site = occ.site
    if not occ.is_def:
        return definition_line(site, here)
    uses = len(site.refs)
    text = f"{uses} use{'s' if uses != 1 else ''} of this definition"
    others = [s for s in ix.sites_named(site.space, site.name) if s is not site]
    if others:
        lines = ", ".join(where(s.path, s.node.line, here) for s in others[:5])
        text += f"; `{site.name}` is also defined at {lines}" + (" ..." if len(others) > 5 else "")
    return text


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
            found = names.occurrence_at(analysis, path, offset)
            if found is not None:
                text += "\n\n" + name_doc(found[0], found[1], path)
    if not text or span is None:
        return None
    return types.Hover(
        contents=types.MarkupContent(kind=types.MarkupKind.Markdown, value=text),
        range=analysis.range(path, *span),
    )
