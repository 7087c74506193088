"""mgfe-lsp: the language server (pygls 2.x over stdio), one module per LSP feature.

Handlers in `app.py` are thin; the modules here hold plain functions over a document snapshot
(`documents.Analysis`) that the tests call without any LSP machinery. No analysis lives here:
the parser, the checker, the linter's configuration and suppressions and the formatter do it.
"""
