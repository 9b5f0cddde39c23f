"""The ``armlab`` command: ``armlab serve`` runs the lab server, ``armlab bench`` prints figures."""

from __future__ import annotations

import argparse
import sys
from importlib import import_module

# bench name -> module in app.bench; each module has ``main(args: list[str]) -> int``.
BENCHES: dict[str, str] = {
    "api": "app.bench.api",
    "dynamics": "app.bench.dynamics",
    "labs": "app.bench.labs",
    "plant": "app.bench.plant",
    "web": "app.bench.web",
}


def _bench(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="armlab bench", add_help=False, description=(
        "Print figures an instructor can use to size a server (no pass/fail). "
        "`armlab bench NAME --help` lists a bench's own options."))
    parser.add_argument("-h", "--help", action="store_true", help="show this help and exit")
    parser.add_argument("which", nargs="*", default=[], help=f"any of {list(BENCHES)}; all if none")
    args, rest = parser.parse_known_args(argv)
    unknown = [w for w in args.which if w not in BENCHES]
    if unknown:
        parser.error(f"unknown bench {unknown}; choose from {list(BENCHES)}")
    if args.help and not args.which:
        parser.print_help()
        return 0
    if args.help:  # each named bench prints its own options
        rest = ["--help"]
    status = 0
    for name in args.which or list(BENCHES):
        try:
            status |= import_module(BENCHES[name]).main(rest)
        except SystemExit as exc:  # argparse's --help (0) or a usage error (2)
            if exc.code:
                return int(exc.code)
    return status


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    commands = {"bench": _bench}
    try:
        serve = import_module("app.web.serve")
        commands["serve"] = serve.main
    except ModuleNotFoundError as exc:  # the web layer is optional for headless installs
        if exc.name != "app.web.serve":
            raise
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in commands:
        print(f"usage: armlab {{{','.join(commands)}}} ...", file=sys.stderr)
        return 0 if argv and argv[0] in ("-h", "--help") else 2
    return int(commands[argv[0]](argv[1:]) or 0)


if __name__ == "__main__":
    raise SystemExit(main())
