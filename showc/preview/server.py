"""``serve``: the preview on a viser server of its own, until Ctrl-C or ``stop``
(``served``: the same as a context manager, for tests and notebooks).

The server binds the address ``check_address`` normalised, behind the Host/Origin guard
(``showc.preview.access``), which also guards the soundtrack's routes; viser's own banner
is swallowed, the URL reported through ``on_ready``.
"""

from __future__ import annotations

import contextlib
import io
import threading
from collections.abc import Callable, Iterator

import viser

from showc.model import ShowcError
from showc.preview.access import Headers, check_address, guarded_websockets, request_refusal
from showc.preview.app import Preview
from showc.preview.audio import Clock, inject_script, routes
from showc.preview.frames import Frames
from showc.preview.settings import DEFAULT_SETTINGS, PreviewSettings
from showc.preview.soundtrack import soundtrack_of

__all__ = ["serve", "served"]


@contextlib.contextmanager
def served(
    data: Frames,
    *,
    host: str = "127.0.0.1",
    port: int = 8080,
    settings: PreviewSettings = DEFAULT_SETTINGS,
) -> Iterator[tuple[Preview, str]]:
    """The preview of ``data`` on a server of its own, as ``(preview, url)``, for the
    block's duration (playback not started; stopped with the server at the end).

    Binds ``host:port`` as normalised by :func:`check_address` (viser moves to the next
    free port if ``port`` is taken; 0 picks any free port). Requests whose ``Host`` or
    ``Origin`` is not this address get HTTP 403 (:func:`request_refusal`), the
    soundtrack's routes (``showc.preview.audio``) included. The soundtrack
    (:func:`soundtrack_of`) is read before the server starts: a bad one is an
    ``InputError``.
    """
    address = check_address(host, port)
    track = soundtrack_of(data)
    served: list[int] = []
    preview: Preview | None = None

    def refusal(headers: Headers) -> str | None:
        return request_refusal(headers, address, served[0] if served else None)

    def clock() -> Clock:
        if preview is None:
            raise RuntimeError("the preview is not ready")
        return preview.clock()

    playing = track is not None and track.has_audio
    extra = routes(track, clock) if track is not None and playing else None
    page = inject_script if playing else None
    # viser prints a banner of its own; the CLI reports the URL through on_ready instead.
    with (
        contextlib.redirect_stdout(io.StringIO()),
        guarded_websockets(refusal, routes=extra, page=page) as guarded,
    ):
        server = viser.ViserServer(host=address.bind, port=port, label=None, verbose=False)
    try:
        if not guarded:
            raise ShowcError(
                f"viser {viser.__version__} no longer serves through websockets' serve(): "
                "cannot check Origin and Host, so not serving the preview"
            )
        preview = Preview(data, server, settings=settings, soundtrack=track)
        served.append(server.get_port())
        yield preview, address.url(server.get_port())
    finally:
        if preview is not None:
            preview.close()
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()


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

    The server as :func:`served` makes it, with wall-clock playback running; calls
    ``on_ready(url)`` with the URL actually served once the scene is ready. Returns after
    Ctrl-C (KeyboardInterrupt) or when ``stop`` is set, having stopped playback and the
    server.
    """
    try:
        with served(data, host=host, port=port, settings=settings) as (preview, url):
            preview.start()
            if on_ready is not None:
                on_ready(url)
            event = stop if stop is not None else threading.Event()
            while not event.wait(0.25):
                pass
    except KeyboardInterrupt:
        pass
