"""``wolfnav scenarios``: list the built-in scenarios."""

from __future__ import annotations

import argparse
import textwrap

from wolfnav.world import list_scenarios


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``scenarios``."""
    p = sub.add_parser("scenarios", help="list the built-in scenarios")
    p.add_argument("--long", action="store_true", help="also print each description")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Print one built-in scenario per line."""
    for name, description in list_scenarios():
        print(name)
        if args.long and description:
            print(textwrap.indent(textwrap.fill(description, 76), "    "))
    return 0
