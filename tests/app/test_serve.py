"""app.serve: every accepted connection gets TCP_NODELAY, also behind the multi-worker supervisor.

With plain ``uvicorn --workers 2`` the listener has proto 0, asyncio then leaves Nagle on, and each
keep-alive request after the first waits ~40 ms for the client's delayed ACK (app/serve.py). These
tests accept a connection the way a worker does (an asyncio server on the pre-bound socket, after
the socket crossed a process boundary by pickling as the supervisor's spawn does) and read the
option on the accepted socket.
"""

from __future__ import annotations

import asyncio
import multiprocessing.reduction
import pickle
import socket

import pytest

from app.serve import APP, TcpConfig


def _nodelay_of_accepted(listener: socket.socket) -> int:
    """TCP_NODELAY of a connection accepted by an asyncio server on ``listener`` (as uvicorn's worker)."""
    seen: list[int] = []

    class Probe(asyncio.Protocol):
        def connection_made(self, transport):
            seen.append(transport.get_extra_info("socket").getsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY))
            transport.close()

    async def main():
        server = await asyncio.get_running_loop().create_server(Probe, sock=listener)
        port = listener.getsockname()[1]
        _, writer = await asyncio.open_connection("127.0.0.1", port)
        for _ in range(200):
            if seen:
                break
            await asyncio.sleep(0.01)
        writer.close()
        server.close()
        await server.wait_closed()

    asyncio.run(main())
    return seen[0]


def _through_spawn(sock: socket.socket) -> socket.socket:
    """The socket as a spawned worker receives it (multiprocessing's socket reduction)."""
    buf = multiprocessing.reduction.ForkingPickler.dumps(sock)
    return pickle.loads(buf)


def test_tcp_config_listener_reports_ipproto_tcp_and_nodelay():
    sock = TcpConfig(APP, host="127.0.0.1", port=0).bind_socket()
    try:
        assert sock.proto == socket.IPPROTO_TCP
        assert sock.getsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY) != 0
    finally:
        sock.close()


@pytest.mark.parametrize("spawned", [False, True], ids=["in-process", "through-spawn"])
def test_connections_accepted_on_the_tcp_config_listener_have_nodelay(spawned):
    sock = TcpConfig(APP, host="127.0.0.1", port=0).bind_socket()
    listener = _through_spawn(sock) if spawned else sock
    try:
        assert _nodelay_of_accepted(listener) != 0
    finally:
        listener.close()
        sock.close()


def test_fmax_cli_has_a_serve_command_with_the_service_options():
    from app import cli

    with pytest.raises(SystemExit) as exc:
        cli.main(["serve", "--help"])
    assert exc.value.code == 0
