"""python -m splinecast.viewer: parse, load, serve, print the URL first."""
import sys
import webbrowser

from .. import Error


def main(argv=None) -> None:
    from .options import parse  # noqa: PLC0415
    opts = parse(argv)
    try:
        from .server import Server  # noqa: PLC0415
    except ImportError as e:
        sys.exit(f"splinecast.viewer: {e.name} is missing: pip install 'splinecast[viewer]' "
                 f"(or pip install aiohttp)")
    from .document import Document  # noqa: PLC0415
    a = opts.args
    try:
        doc = Document(opts)
    except (Error, OSError, ValueError) as e:
        sys.exit(f"splinecast.viewer: {e}")
    try:
        srv = Server(doc, a.host, a.port, loopback=a.loopback)
    except OSError as e:
        doc.close()
        sys.exit(f"splinecast.viewer: cannot listen on {a.host}:{a.port}: {e.strerror}")
    if not a.loopback:
        print(f"splinecast.viewer: warning: listening on {a.host}, not loopback: whoever can "
              f"reach it and holds the token can edit and save", file=sys.stderr)

    def ready():
        print(f"viewer: {srv.url}", flush=True)
        if not a.no_browser:
            webbrowser.open(srv.url)

    srv.run(ready)


if __name__ == "__main__":
    main()
