"""The `mcbf` command line."""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mcbf", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p_main = sub.add_parser("main", help="run the main job (the paper's experiments) into a directory")
    p_main.add_argument("--out", default="out", help="output directory (default: out)")
    args = parser.parse_args(argv)
    if args.command == "main":
        from mcbf import _core

        print(f"mcbf {_core.__version__}")
        return 0
    return 2


if __name__ == "__main__":
    sys.exit(main())
