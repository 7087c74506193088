"""Moved to `mgfe_lsp.workspace.loader` (kept so that existing imports keep working)."""

from mgfe_lsp.workspace.loader import Loader, norm

__all__ = ["Loader", "norm"]
