"""The ``armlab`` command: ``armlab serve`` runs the lab server, ``armlab bench`` prints figures.

``armlab --help`` lists the subcommands with what each does; ``armlab COMMAND --help``
gives a command's own options.
"""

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


#: subcommand -> one line on what it does (``armlab --help``)
COMMANDS: dict[str, str] = {
    "serve": "run the lab server for a class on one port: the labs' pages, their 3D view "
             "and the REST API",
    "bench": "print figures for sizing a server: sessions held in real time, speed, latency",
}


def usage(commands: dict[str, object]) -> str:
    """The top-level help: what armlab is, then each subcommand and its line.

    >>> print(usage({"serve": None, "bench": None}).splitlines()[0])
    usage: armlab {serve,bench} ...
    """
    names = [c for c in COMMANDS if c in commands]
    width = max(len(c) for c in names)
    lines = [f"usage: armlab {{{','.join(names)}}} ...", "",
             "armlab: an interactive lab for the lecture on model-based nonlinear robot arm "
             "control.", "", "commands:"]
    lines += [f"  {c:<{width}}  {COMMANDS[c]}" for c in names]
    lines += ["", "`armlab COMMAND --help` lists a command's own options."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    commands = {"serve": None, "bench": _bench}
    try:
        serve = import_module("app.web.serve")
        commands["serve"] = serve.main
    except ModuleNotFoundError as exc:  # the web layer is optional for headless installs
        if exc.name != "app.web.serve":
            raise
        del commands["serve"]
    if argv and argv[0] in ("-h", "--help"):
        print(usage(commands))
        return 0
    if not argv or argv[0] not in commands:
        if argv:
            print(f"armlab: unknown command {argv[0]!r}", file=sys.stderr)
        print(usage(commands), file=sys.stderr)
        return 2
    return int(commands[argv[0]](argv[1:]) or 0)


if __name__ == "__main__":
    raise SystemExit(main())
