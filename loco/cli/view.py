"""``mp-ompl view DIR``: serve the replay of a run folder on 127.0.0.1 and print its URL."""

from __future__ import annotations

import argparse

from mp_ompl.errors import MpOmplError

ERRORS = (MpOmplError,)


def register(subparsers: argparse._SubParsersAction) -> None:
    from loco.view.server import DEFAULT_PORT

    parser = subparsers.add_parser(
        "view",
        help="replay a run folder (written with --out) in a web browser",
        description="Serve the replay of DIR (a folder written by --out: log.npz, "
        "events.jsonl, summary.json, and replay.json when the run recorded one) on "
        "127.0.0.1 and print its URL; open it in a browser (from another machine through "
        "a forwarded port). The page needs no internet access. Ctrl-C stops the server. "
        "Exit 2 for a missing or partial folder, a corrupt log or a busy port.",
    )
    parser.add_argument("dir", help="run folder")
    parser.add_argument(
        "--port", type=int, default=DEFAULT_PORT,
        help=f"TCP port on 127.0.0.1 (default {DEFAULT_PORT}; 0: any free port)",
    )  # fmt: skip
    parser.add_argument(
        "--html", action="store_true",
        help="write DIR/replay.html (one file, opens without a server) instead of serving",
    )  # fmt: skip
    parser.add_argument(
        "--mp4", action="store_true",
        help="write DIR/replay.mp4, rendered by headless Chromium (no OpenGL needed)",
    )  # fmt: skip
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import sys

    from loco.view.server import serve_run, write_standalone

    if args.html:
        print(write_standalone(args.dir))
        return 0
    if args.mp4:
        from loco.view.video import write_browser_mp4

        print(write_browser_mp4(args.dir, progress=sys.stderr.isatty()))
        return 0
    server = serve_run(args.dir, args.port)
    print(f"replay of {args.dir}: {server.url}  (Ctrl-C stops)", flush=True)
    sys.stdout.flush()
    server.serve_forever()
    return 0
