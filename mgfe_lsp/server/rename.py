"""textDocument/prepareRename and rename: a definition and exactly the uses that read it, in
every file of the include graph; another definition of the same name keeps its uses.

A new name must be a valid MGF name (MG106: leading underscores, an ASCII letter, visible
ASCII) and must not start with `_` (reserved, MG209). A rename that would change what some
other use reads is refused: the new name must not capture a use of another definition (a use
of the new name after our definition that reads an earlier one), and no definition of the new
name may sit between our definition and one of its uses.
"""

from __future__ import annotations

from lsprotocol import types

from mgfe_lsp.entities import is_name
from mgfe_lsp.server import names
from mgfe_lsp.server.documents import Analysis, path_to_uri


class RenameError(Exception):
    """Why a rename is refused (sent to the client as the request's error)."""


def prepare(
    analysis: Analysis, path: str, pos: types.Position
) -> types.PrepareRenamePlaceholder | None:
    found = names.occurrence_at(analysis, path, analysis.offset(path, pos))
    if found is None:
        return None
    occ = found[1]
    start, end = occ.span
    rng = analysis.range(path, start, end)
    return types.PrepareRenamePlaceholder(range=rng, placeholder=occ.name)


def check_name(ix: names.NameIndex, site: names.Site, new: str) -> None:
    if not is_name(new):
        raise RenameError(
            f"`{new}` is not a valid MGF name: leading underscores, then an ASCII letter, "
            "then visible ASCII characters"
        )
    if new.startswith("_"):
        raise RenameError(f"`{new}`: names starting with `_` are reserved for the parser")
    if new == site.name:
        return
    others = ix.sites_named(site.space, new)
    if not others:
        return
    if site.space == names.OBJECT:
        raise RenameError(f"an object `{new}` already exists: the two would merge")
    ref_seqs = [ix.seq_of(n) for _, n, _ in ix.refs_of(site)]
    last_use = max(ref_seqs, default=site.seq)
    for o in others:
        if site.seq < o.seq < last_use and any(o.seq < r for r in ref_seqs):
            raise RenameError(
                f"`{new}` is defined again at line {o.node.line + 1} of "
                f"{o.path.rsplit('/', 1)[-1]}, before a use of `{site.name}`: that use would "
                "read the other definition"
            )
        for p, n, _ in ix.refs_of(o):
            if o.seq < site.seq < ix.seq_of(n):
                raise RenameError(
                    f"a use of `{new}` at line {n.line + 1} of {p.rsplit('/', 1)[-1]} would "
                    f"read the renamed `{site.name}` instead of its own definition"
                )


def rename(
    analysis: Analysis, path: str, pos: types.Position, new: str
) -> types.WorkspaceEdit | None:
    found = names.occurrence_at(analysis, path, analysis.offset(path, pos))
    if found is None:
        return None
    ix, occ = found
    check_name(ix, occ.site, new)
    changes: dict[str, list[types.TextEdit]] = {}
    for p, node, word, _ in ix.occurrences(occ.site):
        w = node.word_spans()[word]
        edit = types.TextEdit(range=analysis.range(p, w.start, w.end), new_text=new)
        changes.setdefault(path_to_uri(p), []).append(edit)
    return types.WorkspaceEdit(changes=changes)
