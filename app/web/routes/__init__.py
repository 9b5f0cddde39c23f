"""Routers, one per resource: labs, sessions, pages, the websocket relay, docs."""
