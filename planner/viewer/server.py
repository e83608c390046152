"""``smplan view``'s local server: the page (``page.page_html``) from memory, on the loopback
interface only, with the standard library's threading HTTP server. The page needs nothing
else: no websocket, no further file."""
from __future__ import annotations

import logging
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

log = logging.getLogger(__name__)

HOST = "127.0.0.1"


class ViewServer(ThreadingHTTPServer):
    """Serves one page at ``/`` (and ``/index.html``); 404 for anything else."""

    daemon_threads = True

    def __init__(self, page: str, port: int, host: str = HOST):
        self.page = page.encode("utf-8")
        super().__init__((host, port), _Handler)

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        return f"http://{host}:{port}/"


class _Handler(BaseHTTPRequestHandler):
    server: ViewServer

    def do_GET(self) -> None:          # noqa: N802 (the http.server name)
        if self.path.split("?", 1)[0] not in ("/", "/index.html"):
            self.send_error(HTTPStatus.NOT_FOUND)
            return
        body = self.server.page
        self.send_response(HTTPStatus.OK)
        self.send_header("Content-Type", "text/html; charset=utf-8")
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, format: str, *args) -> None:   # library code logs, never prints
        log.debug("%s %s", self.address_string(), format % args)


def serve(page: str, port: int = 0, host: str = HOST) -> ViewServer:
    """A bound server for ``page`` (port 0: any free port); the caller runs
    ``serve_forever()`` and ``server_close()``. Raises OSError when the port is taken."""
    return ViewServer(page, port, host)
