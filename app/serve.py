"""Start the service: uvicorn on ``app.main:app``, with one or several worker processes.

    fmax serve [--host 127.0.0.1] [--port 8000] [--workers N] [--log-level info] [--no-access-log]
    python -m app.serve ...

Why not plain ``uvicorn --workers N``: the multi-worker supervisor binds the listening socket
itself, with ``proto`` 0, and accepted connections inherit it; asyncio enables ``TCP_NODELAY``
only on sockets that report ``IPPROTO_TCP``, so with ``--workers 2`` every keep-alive request after
the first waited for the client's delayed ACK (about 40 ms on Linux; uvicorn issue 3149). Measured
here: GET /healthz on a kept-alive connection took 44 ms with ``uvicorn --workers 2`` and 2-3 ms
with one worker. :class:`TcpConfig` binds the listener as a TCP socket (``proto`` =
``IPPROTO_TCP``, and ``TCP_NODELAY`` set on it, which Linux copies to accepted sockets), so every
connection gets ``TCP_NODELAY`` whatever the number of workers (tests/app/test_serve.py).
"""

from __future__ import annotations

import argparse
import os
import socket
from collections.abc import Sequence

import uvicorn
from uvicorn.supervisors import Multiprocess

APP = "app.main:app"


class TcpConfig(uvicorn.Config):
    """uvicorn configuration whose pre-bound listener is a TCP socket with TCP_NODELAY."""

    def bind_socket(self) -> socket.socket:
        sock = super().bind_socket()
        if sock.family not in (socket.AF_INET, socket.AF_INET6):
            return sock  # a Unix socket: nothing to do
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        tcp = socket.socket(sock.family, sock.type, socket.IPPROTO_TCP, fileno=sock.detach())
        tcp.set_inheritable(True)
        return tcp


def serve(host: str = "127.0.0.1", port: int = 8000, workers: int = 1, log_level: str = "info",
          access_log: bool = True) -> None:
    """Run the service in the foreground until SIGINT/SIGTERM (``workers`` > 1: a supervisor and
    that many worker processes sharing one listening socket)."""
    config = TcpConfig(APP, host=host, port=port, workers=workers, log_level=log_level, access_log=access_log)
    if config.workers > 1:
        Multiprocess(config, sockets=[config.bind_socket()]).run()
    else:
        uvicorn.Server(config).run(sockets=[config.bind_socket()])


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--host", default=os.environ.get("FMAX_HOST", "127.0.0.1"), help="address to listen on (FMAX_HOST)")
    ap.add_argument("--port", type=int, default=int(os.environ.get("FMAX_PORT", "8000")), help="port (FMAX_PORT)")
    ap.add_argument("--workers", type=int, default=int(os.environ.get("WEB_CONCURRENCY", "1")),
                    help="web worker processes (WEB_CONCURRENCY); each runs its own job dispatcher")
    ap.add_argument("--log-level", default="info", choices=["critical", "error", "warning", "info", "debug", "trace"])
    ap.add_argument("--no-access-log", action="store_true", help="no uvicorn access log (the service logs each request as JSON)")


def run_from_args(args: argparse.Namespace) -> int:
    serve(host=args.host, port=args.port, workers=args.workers, log_level=args.log_level,
          access_log=not args.no_access_log)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="fmax serve", description="start the fmax service")
    add_arguments(ap)
    return run_from_args(ap.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
