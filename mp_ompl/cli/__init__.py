"""The ``mp-ompl`` console script.

Subcommands are plugins: each package of the distribution (or any other installed
distribution) declares its subcommand modules under the entry-point group
``mp_ompl.subcommands`` (``pyproject.toml``), so this module names no package above it.
Each subcommand lives in the package it belongs to and exposes two names:
``register(subparsers)``, which adds its parser and sets ``run`` (``args -> exit code``)
as the parser default, and ``ERRORS``, the tuple of exception types that are the
user's fault (bad input) and become a one-line message with exit code 2.
Subcommand modules must import cheaply: heavy imports go inside ``run``.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import importlib.metadata
import os
import sys
from collections.abc import Sequence
from typing import NoReturn

#: Entry-point group of the subcommand modules.
ENTRY_POINT_GROUP = "mp_ompl.subcommands"


def discover_subcommands() -> tuple[str, ...]:
    """Modules declared under :data:`ENTRY_POINT_GROUP`, ordered by subcommand name; this
    package's own ``plan`` alone when the distribution's metadata is not installed."""
    points = importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)
    found = tuple(dict.fromkeys(p.value for p in sorted(points, key=lambda p: p.name)))
    return found or ("mp_ompl.cli.plan",)


#: Modules providing subcommands, in the order ``--help`` lists them.
SUBCOMMAND_MODULES: tuple[str, ...] = discover_subcommands()

EXIT_USAGE = 2
#: Exit code after Ctrl-C (128 + SIGINT, as shells report it).
EXIT_INTERRUPTED = 130


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line on stderr, not usage plus message."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def build_parser() -> tuple[argparse.ArgumentParser, tuple[type[BaseException], ...]]:
    """The full parser and the exception types every subcommand reports as user errors."""
    parser = _Parser(prog="mp-ompl", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    errors: list[type[BaseException]] = []
    for name in SUBCOMMAND_MODULES:
        module = importlib.import_module(name)
        module.register(sub)
        errors.extend(module.ERRORS)
    return parser, tuple(errors)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the process exit code (0 success, 1 failure, 2 bad input,
    130 interrupted)."""
    parser, user_errors = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args))
    except user_errors as exc:
        print(f"mp-ompl {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        # Ctrl-C: one line, not a traceback. A campaign has flushed its finished trials
        # on the way out, and the same command resumes from them.
        print(f"mp-ompl {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # The reader went away (``mp-ompl ... | head``): not an error of ours. Point
        # stdout at /dev/null so the interpreter's final flush doesn't raise again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
        return 1
    finally:
        with contextlib.suppress(BrokenPipeError):
            sys.stdout.flush()
        sys.stderr.flush()


def console_main() -> None:
    """Entry point of the installed ``mp-ompl`` script."""
    sys.exit(main())
