"""The browser app: a viser server, one simulation per tab (or one shared)."""
