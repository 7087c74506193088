"""textDocument/documentLink: the files an `i`, `ies`, `texture`, `ktgridfile` or
`albedogridfile` line names, resolved relative to the file that names them (as the checker
does); a file that does not exist gets no link (its diagnostic says so)."""

from __future__ import annotations

import os

from lsprotocol import types

from mgfe_lsp.server.documents import Analysis, path_to_uri
from mgfe_lsp.syntax.tree import Node
from mgfe_lsp.workspace.includes import is_absolute, resolve

_PATH_WORD = {"i": 1, "ies": 1, "ktgridfile": 1, "albedogridfile": 1}


def path_word(node: Node) -> int | None:
    """The index of the file-name word of an entity line, if it names a file."""
    words = node.words
    kw, n = words[0], len(words)
    if kw in _PATH_WORD:
        return 1 if n > 1 else None
    if kw == "texture":
        roles = node.roles
        if n == 4 and len(roles) > 2 and roles[2] == "NUMBER":
            return 1
        if n == 6:
            return 3
    return None


def target(analysis: Analysis, path: str, word: str) -> str | None:
    if is_absolute(word):
        return None  # absolute paths are an error in MGF (MG402); no link
    t = resolve(path, word)
    return t if t in analysis.texts or os.path.isfile(t) else None


def document_links(analysis: Analysis, path: str) -> list[types.DocumentLink] | None:
    parse = analysis.parse(path)
    if parse is None:
        return None
    out = []
    for node in parse.entities():
        i = path_word(node)
        if i is None:
            continue
        t = target(analysis, path, node.words[i])
        if t is None:
            continue
        w = node.word_spans()[i]
        out.append(
            types.DocumentLink(
                range=analysis.range(path, w.start, w.end),
                target=path_to_uri(t),
                tooltip=os.path.basename(t),
            )
        )
    return out
