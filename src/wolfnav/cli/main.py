"""Entry point of the ``wolfnav`` command: parses arguments and dispatches to a subcommand.

Each subcommand lives in its own module of this package and exposes
``add_parser(subparsers)`` and ``run(args) -> int``. Errors of ours become a one-line
message on stderr and exit status 2, never a traceback; Ctrl-C one line and exit status 130
(no compiled kernel returns to Python an object that Numba builds by running Python code,
so a Ctrl-C always lands in plain Python: ``planners/swarm_step.py``).
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import sys
from collections.abc import Sequence
from typing import NoReturn

from wolfnav import __version__
from wolfnav.errors import WolfnavError

SUBCOMMANDS = ("run", "scenarios", "optimize", "bench", "generate")
# Options whose value may start with a minus sign (a point such as -0.5,-1.5, which argparse
# would otherwise take for an option).
POINT_OPTIONS = ("--start", "--goal")
_NEGATIVE = re.compile(r"-[\d.]")


def join_negative_points(argv: Sequence[str]) -> list[str]:
    """``--start -0.5,2`` as ``--start=-0.5,2``: a negative coordinate reaches its option."""
    out: list[str] = []
    tokens = list(argv)
    i = 0
    while i < len(tokens):
        token = tokens[i]
        if token in POINT_OPTIONS and i + 1 < len(tokens) and _NEGATIVE.match(tokens[i + 1]):
            out.append(f"{token}={tokens[i + 1]}")
            i += 2
            continue
        out.append(token)
        i += 1
    return out


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr (exit status 2), naming the
    bad option and where the usage is, instead of argparse's usage block."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser, with every subcommand registered."""
    parser = OneLineParser(
        prog="wolfnav",
        description="Online path planning of mobile robots in unknown 2-D worlds with the "
        "adaptive grey wolf optimizer (MGWO) and honest baselines.",
    )
    parser.add_argument("--version", action="version", version=f"wolfnav {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in SUBCOMMANDS:
        module = importlib.import_module(f"wolfnav.cli.{name}")
        module.add_parser(sub)
    return parser


def _interrupted(exc: BaseException) -> int:
    """Ctrl-C: one line, with what was kept and how to resume (the notes a subcommand added
    to the exception), and the status a shell gives a command stopped by SIGINT."""
    notes = getattr(exc, "__notes__", None) or getattr(exc.__cause__, "__notes__", None) or []
    print("; ".join(["wolfnav: interrupted", *notes]), file=sys.stderr, flush=True)
    return 130  # 128 + SIGINT


def _dispatch(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    args = parser.parse_args(join_negative_points(sys.argv[1:] if argv is None else argv))
    if args.command is None:
        parser.print_help()
        return 2
    return int(args.handler(args) or 0)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the process exit status."""
    try:
        return _dispatch(argv)
    except WolfnavError as exc:
        print(f"wolfnav: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        return _interrupted(exc)
    except Exception as exc:
        # Imported here: wolfnav._jit imports Numba, and until main() runs a Ctrl-C is
        # Python's (a traceback), so this module's imports are kept light.
        from wolfnav._jit import interrupted_in_kernel

        if not interrupted_in_kernel(exc):
            raise
        return _interrupted(exc)
    except BrokenPipeError:
        # The reader of our output went away (``wolfnav ... | head``): stop quietly, and
        # keep Python from complaining again when it flushes stdout at exit.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141  # 128 + SIGPIPE, as a shell reports a command stopped by a closed pipe


if __name__ == "__main__":
    sys.exit(main())
