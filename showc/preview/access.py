"""Where the preview listens and which requests it answers (no viser).

``check_address`` normalises ``--host``/``--port`` before anything is loaded (a bad
address fails fast with one line). ``request_refusal`` is the Host/Origin guard against
DNS rebinding and cross-site websocket hijacking; ``guarded_websockets`` installs it in
front of viser's websockets server for as long as the server takes to bind, and may
answer paths of its own there (the soundtrack's routes, behind the same guard) and add a
script to viser's page.
"""

from __future__ import annotations

import contextlib
import gzip
import http
import ipaddress
import socket
import threading
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

from showc.model import ShowcError

__all__ = [
    "Headers",
    "Reply",
    "ServeAddress",
    "check_address",
    "guarded_websockets",
    "request_refusal",
]


@runtime_checkable
class MultiHeaders(Protocol):
    """Request headers that may repeat a name (``websockets.datastructures.Headers``)."""

    def get_all(self, key: str) -> list[str]: ...


Headers = MultiHeaders | Mapping[str, str]

Reply = tuple[int, dict[str, str], bytes]
"""An HTTP reply of our own: (status, headers, body)."""
Routes = Callable[[str, Headers], Reply | None]
"""(path without the query, request headers) -> our reply, or None for viser's."""
PAGE_PATHS = ("/", "/index.html")


@dataclass(frozen=True)
class ServeAddress:
    """Where the preview listens, normalised from ``--host``.

    ``bind`` is what the server binds (a canonical numeric address, or the host name as
    given); ``url_host`` the host of the URL to open (loopback when binding every
    interface); ``all_interfaces`` for 0.0.0.0 / :: (``--host 0`` is 0.0.0.0);
    ``exposed`` when other machines can connect (every interface, or an address that is
    not loopback); ``names`` the host names (lowercase) a browser may send in ``Host`` and
    ``Origin`` besides IP literals, which DNS rebinding cannot forge.
    """

    bind: str
    url_host: str
    all_interfaces: bool
    exposed: bool
    names: frozenset[str]

    def url(self, port: int) -> str:
        return f"http://{self.url_host}:{port}"


def _ip(text: str) -> ipaddress.IPv4Address | ipaddress.IPv6Address | None:
    try:
        return ipaddress.ip_address(text)
    except ValueError:
        return None


def _shorthand_ipv4(host: str) -> ipaddress.IPv4Address | None:
    """``0``, ``127.1``, ``0x7f000001``: what inet_aton (and so the resolver) reads them as."""
    if not host or any(not (c.isdigit() or c in ".xXabcdefABCDEF") for c in host):
        return None
    try:
        return ipaddress.IPv4Address(socket.inet_aton(host))
    except (OSError, ValueError):
        return None


def check_address(host: str, port: int) -> ServeAddress:
    """The normalised address to serve on; ShowcError unless ``host`` is an address this
    machine can bind and ``port`` is 0..65535 (viser binds in a background thread: a bad
    address there used to print a traceback and leave ``serve`` waiting forever).

    Numeric shorthands (``0``, ``127.1``, ``0x7f000001``) become the address they mean.
    """
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ShowcError(f"--port must be 0-65535, got {port!r}")
    bare = host[1:-1] if host.startswith("[") and host.endswith("]") else host
    ip = _ip(bare) or _shorthand_ipv4(host)
    try:
        infos = socket.getaddrinfo(str(ip) if ip else host, None, type=socket.SOCK_STREAM)
        family, kind, _, _, addr = infos[0]
        with socket.socket(family, kind) as probe:
            probe.bind((addr[0], 0))
    except (OSError, UnicodeError, ValueError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        raise ShowcError(f"cannot serve on --host {host}: {reason}") from None
    resolved = [ipaddress.ip_address(str(info[4][0]).split("%")[0]) for info in infos]
    every = any(a.is_unspecified for a in resolved)
    exposed = every or any(not a.is_loopback for a in resolved)
    names = {"localhost"}
    if ip is None:
        names.add(host.lower().rstrip("."))
    if exposed:
        names |= {socket.gethostname().lower(), socket.getfqdn().lower()}
    if ip is None:
        return ServeAddress(host, host, every, exposed, frozenset(names))
    bind = str(ip)
    if every:
        url_host = "127.0.0.1" if ip.version == 4 else "[::1]"
    else:
        url_host = bind if ip.version == 4 else f"[{bind}]"
    return ServeAddress(bind, url_host, every, exposed, frozenset(names))


def _host_port(value: str) -> tuple[str, int] | None:
    """``(host, port)`` of a ``Host`` header or an origin's authority, lowercase; None if
    malformed. The port defaults to 80 (plain http)."""
    value = value.strip().lower()
    if value.startswith("["):
        end = value.find("]")
        name, rest = value[1:end], value[end + 1 :]
        if end < 0 or (rest and not rest.startswith(":")) or _ip(name) is None:
            return None
        port = rest[1:] if rest else "80"
    else:
        name, sep, port = value.rpartition(":")
        if not sep:
            name, port = value, "80"
        if ":" in name:
            return None
    if not (port.isdigit() and len(port) <= 5 and name):
        return None
    return name.rstrip("."), int(port)


def request_refusal(headers: Headers, address: ServeAddress, port: int | None) -> str | None:
    """Why a request to the preview must be refused (HTTP 403), or None to serve it.

    ``Host`` must name this server (an IP literal, ``localhost`` or the name served,
    and the port served): another name is a page that had its own domain rebound to this
    machine (DNS rebinding). ``Origin``, when sent (browsers always send it for a
    websocket), must be this same address over http: another is a foreign page
    connecting to the preview (cross-site websocket hijacking).
    """
    if port is None:
        return "the preview is not ready"
    hosts, origins = _all(headers, "Host"), _all(headers, "Origin")
    if len(hosts) != 1 or len(origins) > 1:
        return "one Host header (and at most one Origin) expected"
    host = _host_port(hosts[0])
    if host is None or host[1] != port or not (_ip(host[0]) or host[0] in address.names):
        return f"Host {hosts[0]!r} is not this preview's address"
    if origins:
        origin = origins[0]
        page = _host_port(origin[len("http://") :]) if origin.startswith("http://") else None
        if page != host:
            return f"Origin {origin!r} is not this preview's page"
    return None


def _all(headers: Headers, name: str) -> list[str]:
    """Every value of header ``name`` (websockets' Headers, or a plain mapping)."""
    if isinstance(headers, MultiHeaders):
        return list(headers.get_all(name))
    value = headers.get(name)
    return [] if value is None else [value]


_SERVE_PATCH = threading.Lock()


def _response(reply: Reply) -> Any:
    from websockets.datastructures import Headers as WsHeaders
    from websockets.http11 import Response

    status, headers, body = reply
    phrase = http.HTTPStatus(status).phrase
    return Response(status, phrase, WsHeaders({**headers, "Content-Length": str(len(body))}), body)


def _with_page(response: Any, page: Callable[[bytes], bytes]) -> Any:
    """Viser's page response with ``page`` applied to its (un-gzipped) HTML."""
    if response is None or response.status_code != 200:
        return response
    body = response.body
    if response.headers.get("Content-Encoding") == "gzip":
        body = gzip.decompress(body)
    ctype = response.headers.get("Content-Type", "text/html; charset=utf-8")
    return _response((200, {"Content-Type": ctype, "Cache-Control": "no-store"}, page(body)))


@contextlib.contextmanager
def guarded_websockets(
    refusal: Callable[[Headers], str | None],
    *,
    routes: Routes | None = None,
    page: Callable[[bytes], bytes] | None = None,
) -> Iterator[list[bool]]:
    """While the block runs, websockets servers (viser's) refuse with HTTP 403 every
    request for which ``refusal(headers)`` gives a reason, before viser sees it.

    Requests that pass: ``routes(path, headers)`` may answer them itself (a reply, or
    None to leave them to viser); ``page`` rewrites viser's HTML page (``/``).

    viser builds its server with ``websockets.asyncio.server.serve`` inside its own
    thread, with its own ``process_request`` and no hook of ours; this wraps that call
    for as long as ``ViserServer()`` takes to bind. Yields a list that is non-empty once
    a server was guarded, so the caller can refuse to serve if viser changed.
    """
    import websockets.asyncio.server as ws_server

    real = ws_server.serve
    guarded: list[bool] = []

    def guarded_serve(handler: Any, *args: Any, process_request: Any = None, **kw: Any) -> Any:
        def check(connection: Any, request: Any) -> Any:
            reason = refusal(request.headers)
            if reason is not None:
                return connection.respond(http.HTTPStatus.FORBIDDEN, f"forbidden: {reason}\n")
            path = request.path.partition("?")[0]
            upgrade = request.headers.get("Upgrade", "").lower() == "websocket"
            if routes is not None and not upgrade:
                reply = routes(path, request.headers)
                if reply is not None:
                    return _response(reply)
            response = None if process_request is None else process_request(connection, request)
            if page is not None and not upgrade and path in PAGE_PATHS:
                return _with_page(response, page)
            return response

        guarded.append(True)
        return real(handler, *args, process_request=check, **kw)

    with _SERVE_PATCH:
        ws_server.serve = guarded_serve
        try:
            yield guarded
        finally:
            ws_server.serve = real
