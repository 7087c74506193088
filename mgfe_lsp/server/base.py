"""What the feature modules may use of the server (`app.MgfeServer` is the one subclass).

The feature modules cannot import `app` (it imports them, and runs as `__main__`), so they are
typed against this base class instead.
"""

from __future__ import annotations

import abc

from pygls.lsp.server import LanguageServer

from mgfe_lsp.server.documents import Analysis, DocumentStore
from mgfe_lsp.server.publish import Scheduler, ServerSettings


class ServerBase(LanguageServer, abc.ABC):
    store: DocumentStore
    rules_url: str
    #: uri -> result id of the diagnostics last pushed.
    published: dict[str, str]
    settings: ServerSettings
    #: Re-publishes diagnostics after a change.
    scheduler: Scheduler
    #: The same scheduler, by its older name.
    debouncer: Scheduler

    def waits(self) -> None:
        """The request being answered is about to wait (for a check, a thread, a process)."""

    @abc.abstractmethod
    async def analysis(self) -> Analysis:
        """The analysis of the current generation (computed off the event loop)."""
