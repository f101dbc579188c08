"""An interactive viewer in the browser, driven by a session (docs/viewer.md).

    python -m splinecast.viewer VOLUME [view flags as in render] [--store S]
                                [--views +x,-y] [--port N] [--no-browser]

prints `viewer: http://127.0.0.1:PORT/?token=TOKEN` first and opens the
page: orbit, pan and zoom with the mouse, sculpt with brushes at the
picked point, undo and redo (exact), save the coefficients, side views
kept current by every edit.  Needs aiohttp (pip install splinecast[viewer]).

From Python: serve(options) runs the same server; Document is what it
shows and edits, without the web."""
from .camera import ViewSpec  # noqa: F401
from .document import Document  # noqa: F401
from .options import parse  # noqa: F401


def serve(argv=None) -> None:
    """Run the viewer with command-line arguments argv (None: sys.argv)."""
    from .__main__ import main  # noqa: PLC0415
    main(argv)
