"""A ViewContext without a browser, for tests that build views: its GUI hands back plain objects
whose fields the views write (a plot's figure, a markdown's content)."""
from __future__ import annotations

import contextlib

from app.ui.views.base import ViewContext


class _Gui:
    def add_plotly(self, fig, aspect, config):
        return type("H", (), {"figure": None, "remove": lambda self: None})()

    def add_folder(self, title, expand_by_default=True):
        return type("F", (contextlib.nullcontext,), {"remove": lambda self: None})()

    def add_markdown(self, text):
        return type("M", (), {"content": text})()


class _Client:
    gui = _Gui()


def fake_context(lesson) -> ViewContext:
    return ViewContext(_Client(), lesson, contextlib.nullcontext, lambda title: contextlib.nullcontext())
