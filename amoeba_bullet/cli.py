"""The ``amoeba-bullet`` command line.

Each sub-command lives in a module of :mod:`amoeba_bullet.commands` that exposes
``register(subparsers)``; the parser it adds sets ``func`` to a callable taking the parsed
arguments and returning an exit code. Errors a user can cause
(:class:`~amoeba_bullet.errors.UserInputError`) are printed as one line with exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from amoeba_bullet.errors import UserInputError

#: Command modules, in the order ``--help`` lists them. A module that is missing is skipped
#: so that the CLI keeps working while a command is being added.
COMMAND_MODULES = (
    "amoeba_bullet.commands.demo_cmd",
    "amoeba_bullet.commands.configs_cmd",
    "amoeba_bullet.commands.scene_cmd",
    "amoeba_bullet.commands.scan_cmd",
    "amoeba_bullet.commands.run_cmd",
    "amoeba_bullet.commands.compare_cmd",
    "amoeba_bullet.commands.batch_cmd",
    "amoeba_bullet.commands.export_cloud_cmd",
)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line and exit code 2."""

    def error(self, message: str) -> None:  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="amoeba-bullet",
        description="Simulate and plan for the shape-shifting rescue robot AMOEBA-I.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n  amoeba-bullet demo --out out/demo\n  amoeba-bullet configs --json\n",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:
                continue
            raise
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except UserInputError as exc:
        print(f"amoeba-bullet {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"amoeba-bullet {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
