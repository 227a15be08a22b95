"""Headless Chromium and websocket clients, shared by the tests, `armlab shoot` and bench/."""
