"""``wolfnav scenarios``: list the built-in scenarios, each with the first sentence of its
description (``--long``: the whole description; ``--names``: the names alone)."""

from __future__ import annotations

import argparse
import re
import textwrap

from wolfnav.world import list_scenarios


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``scenarios``."""
    p = sub.add_parser("scenarios", help="list the built-in scenarios")
    form = p.add_mutually_exclusive_group()
    form.add_argument("--long", action="store_true", help="print each whole description")
    form.add_argument("--names", action="store_true", help="print the names alone")
    p.set_defaults(handler=run)


_SENTENCE_END = re.compile(r"\.\s+(?=[A-Z])")


def first_sentence(text: str) -> str:
    """The text up to its first full stop that a capital letter follows (or all of it):
    "Fig. 11" does not end a sentence."""
    end = _SENTENCE_END.search(text)
    return text[: end.start() + 1] if end else text


def run(args: argparse.Namespace) -> int:
    """Print one built-in scenario per line, with its description unless ``--names``."""
    names = list_scenarios()
    width = max(len(name) for name, _ in names)
    for name, description in names:
        if args.names or not description:
            print(name)
        elif args.long:
            print(name)
            print(textwrap.indent(textwrap.fill(description, 76), "    "))
        else:
            print(f"{name:<{width}}  {first_sentence(description)}")
    return 0
