"""Registration of the navigation and editing features (one plain-function module each).

`register` is called by `app` with the server and its two helpers (finding a document and its
analysis, and the guard that turns a handler's failure into a logged `None`), so this module
never imports `app` (which also runs as `__main__`). The names index a request needs is built
in a thread of its own, never on the event loop and never behind a running check.
"""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable
from concurrent.futures import ThreadPoolExecutor
from typing import TYPE_CHECKING, Any, TypeVar

from lsprotocol import types
from pygls.exceptions import JsonRpcInvalidParams

from mgfe_lsp.server import completion, definition, hover, links, names, references, rename
from mgfe_lsp.server.documents import Analysis, Document

if TYPE_CHECKING:
    from mgfe_lsp.server.app import MgfeServer

F = TypeVar("F", bound=Callable[..., Any])
Found = tuple[Document, Analysis] | None
_POOL = ThreadPoolExecutor(max_workers=1, thread_name_prefix="mgfe-names")


async def warm_names(analysis: Analysis, path: str) -> None:
    """Build `path`'s names index off the event loop (a no-op when it is cached)."""
    result = analysis.check_for(path)
    if result is not None:
        await asyncio.get_running_loop().run_in_executor(_POOL, names.index_for, result)


def register(
    server: MgfeServer,
    find: Callable[[MgfeServer, str], Awaitable[Found]],
    guarded: Callable[[F], F],
) -> None:
    async def found(ls: MgfeServer, uri: str) -> Found:
        hit = await find(ls, uri)
        if hit is not None:
            await warm_names(hit[1], hit[0].path)
        return hit

    @server.feature(types.TEXT_DOCUMENT_HOVER)
    @guarded
    async def on_hover(ls: MgfeServer, params: types.HoverParams) -> types.Hover | None:
        hit = await found(ls, params.text_document.uri)
        return hover.hover(hit[1], hit[0].path, params.position) if hit else None

    @server.feature(
        types.TEXT_DOCUMENT_COMPLETION, types.CompletionOptions(trigger_characters=[" ", "/"])
    )
    @guarded
    async def on_completion(ls: MgfeServer, params: types.CompletionParams) -> Any:
        hit = await found(ls, params.text_document.uri)
        return completion.complete(hit[1], hit[0].path, params.position) if hit else None

    @server.feature(types.TEXT_DOCUMENT_DEFINITION)
    @guarded
    async def on_definition(ls: MgfeServer, params: types.DefinitionParams) -> Any:
        hit = await found(ls, params.text_document.uri)
        return definition.definition(hit[1], hit[0].path, params.position) if hit else None

    @server.feature(types.TEXT_DOCUMENT_DECLARATION)
    @guarded
    async def on_declaration(ls: MgfeServer, params: types.DeclarationParams) -> Any:
        hit = await found(ls, params.text_document.uri)
        return definition.definition(hit[1], hit[0].path, params.position) if hit else None

    @server.feature(types.TEXT_DOCUMENT_REFERENCES)
    @guarded
    async def on_references(ls: MgfeServer, params: types.ReferenceParams) -> Any:
        hit = await found(ls, params.text_document.uri)
        if hit is None:
            return None
        decl = params.context.include_declaration
        return references.references(hit[1], hit[0].path, params.position, decl)

    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_HIGHLIGHT)
    @guarded
    async def on_highlight(ls: MgfeServer, params: types.DocumentHighlightParams) -> Any:
        hit = await found(ls, params.text_document.uri)
        return references.highlights(hit[1], hit[0].path, params.position) if hit else None

    @server.feature(types.TEXT_DOCUMENT_PREPARE_RENAME)
    @guarded
    async def on_prepare_rename(ls: MgfeServer, params: types.PrepareRenameParams) -> Any:
        hit = await found(ls, params.text_document.uri)
        return rename.prepare(hit[1], hit[0].path, params.position) if hit else None

    # Not guarded: a refused rename must reach the client as an error with its reason.
    @server.feature(types.TEXT_DOCUMENT_RENAME, types.RenameOptions(prepare_provider=True))
    async def on_rename(ls: MgfeServer, params: types.RenameParams) -> Any:
        hit = await found(ls, params.text_document.uri)
        if hit is None:
            return None
        try:
            return rename.rename(hit[1], hit[0].path, params.position, params.new_name)
        except rename.RenameError as e:
            raise JsonRpcInvalidParams(str(e)) from None

    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_LINK)
    @guarded
    async def on_links(ls: MgfeServer, params: types.DocumentLinkParams) -> Any:
        hit = await find(ls, params.text_document.uri)
        return links.document_links(hit[1], hit[0].path) if hit else None
