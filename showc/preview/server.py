"""``serve``: the preview on a viser server of its own, until Ctrl-C or ``stop``.

The server binds the address ``check_address`` normalised, behind the Host/Origin guard
(``showc.preview.access``); viser's own banner is swallowed, the URL reported through
``on_ready``.
"""

from __future__ import annotations

import contextlib
import io
import threading
from collections.abc import Callable

import viser

from showc.model import ShowcError
from showc.preview.access import Headers, check_address, guarded_websockets, request_refusal
from showc.preview.app import Preview
from showc.preview.frames import Frames
from showc.preview.settings import DEFAULT_SETTINGS, PreviewSettings

__all__ = ["serve"]


def serve(
    data: Frames,
    *,
    host: str = "127.0.0.1",
    port: int = 8080,
    on_ready: Callable[[str], None] | None = None,
    settings: PreviewSettings = DEFAULT_SETTINGS,
    stop: threading.Event | None = None,
) -> None:
    """Serve the preview of ``data`` (a CompiledShow or Recording) until Ctrl-C.

    Binds ``host:port`` as normalised by :func:`check_address` (viser moves to the next
    free port if ``port`` is taken; 0 picks any free port) and calls ``on_ready(url)``
    with the URL actually served once the scene is ready. Requests whose ``Host`` or
    ``Origin`` is not this address get HTTP 403 (:func:`request_refusal`). Returns after
    Ctrl-C (KeyboardInterrupt) or when ``stop`` is set, having stopped playback and the
    server.
    """
    address = check_address(host, port)
    served: list[int] = []

    def refusal(headers: Headers) -> str | None:
        return request_refusal(headers, address, served[0] if served else None)

    # viser prints a banner of its own; the CLI reports the URL through on_ready instead.
    with contextlib.redirect_stdout(io.StringIO()), guarded_websockets(refusal) as guarded:
        server = viser.ViserServer(host=address.bind, port=port, label=None, verbose=False)
    served.append(server.get_port())
    preview: Preview | None = None
    try:
        if not guarded:
            raise ShowcError(
                f"viser {viser.__version__} no longer serves through websockets' serve(): "
                "cannot check Origin and Host, so not serving the preview"
            )
        preview = Preview(data, server, settings=settings)
        preview.start()
        if on_ready is not None:
            on_ready(address.url(server.get_port()))
        event = stop if stop is not None else threading.Event()
        while not event.wait(0.25):
            pass
    except KeyboardInterrupt:
        pass
    finally:
        if preview is not None:
            preview.close()
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()
