"""Command line: ``python -m smc paper [--out DIR]`` runs the paper's
comparison (see ``smc.paper``)."""

from __future__ import annotations

import sys
from collections.abc import Sequence


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help"):
        print("usage: python -m smc paper [--out DIR] [--horizon H] [--no-figures] [--no-mcap]")
        print("  paper   reproduce the paper's comparison (python -m smc paper --help)")
        return 0 if args else 2
    command, rest = args[0], args[1:]
    if command == "paper":
        from smc.paper import main as paper_main

        return paper_main(rest)
    print(f"unknown command {command!r}; the commands are: paper", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
