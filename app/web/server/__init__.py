"""The HTTP/websocket server: one viser server for every tab, its boundary checks and the origin rule."""
