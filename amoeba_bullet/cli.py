"""The ``amoeba-bullet`` command line.

Each sub-command lives in a module of :mod:`amoeba_bullet.commands` that exposes
``register(subparsers)``; the parser it adds sets ``func`` to a callable taking the parsed
arguments and returning an exit code. Errors a user can cause
(:class:`~amoeba_bullet.errors.UserInputError`, bad options, and file-system errors such as
a folder that cannot be written) are printed as one line with exit code 2. Options must be
spelt in full (no abbreviations: ``--seed`` is never taken for ``--seeds``). When the reader
of the output goes away (``amoeba-bullet configs --json | head -1``) the command stops
quietly with exit code 141, as a program ended by SIGPIPE does.
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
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
    "amoeba_bullet.commands.study_cmd",
    "amoeba_bullet.commands.bench_cmd",
)


#: Exit code when stdout is closed by its reader (128 + SIGPIPE, as the shell reports it).
EXIT_BROKEN_PIPE = 141


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line and exit code 2, and which takes
    options only spelt in full (an abbreviation could silently mean another option)."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:  # noqa: D401 - argparse API
        m = re.fullmatch(r"argument (--[\w-]+): expected one argument", message)
        if m:  # most often a value starting with "-", taken for an option
            message += f" (write a value that starts with '-' as {m.group(1)}=VALUE)"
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


def os_error_line(exc: OSError) -> str:
    """An OSError as one line naming the file(s): ``'out/x.csv': Permission denied``."""
    if exc.filename is None:
        return str(exc)
    names = repr(os.fsdecode(exc.filename))
    if exc.filename2 is not None:
        names += f" -> {os.fsdecode(exc.filename2)!r}"
    return f"{names}: {exc.strerror or exc}"


def _stdout_to_devnull() -> None:
    """Point stdout at os.devnull so that the interpreter's last flush at exit does not
    fail again on a closed pipe or a full disk."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):
        pass  # stdout is no real file (a test's capture): nothing is flushed at exit


def _flush_stdout_or_drop() -> None:
    """Flush what a failed command printed; if stdout itself cannot be written, drop it."""
    try:
        sys.stdout.flush()
    except OSError:
        _stdout_to_devnull()


def _command_parser(parser: argparse.ArgumentParser, args) -> argparse.ArgumentParser:
    """The (sub-)parser of the command ``args`` names (``scene generate``: the innermost)."""
    for dest in ("command", "scene_command"):
        sub = next((a for a in parser._actions if isinstance(a, argparse._SubParsersAction)), None)
        name = getattr(args, dest, None)
        if sub is None or name not in sub.choices:
            break
        parser = sub.choices[name]
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        code = _main(argv)
        sys.stdout.flush()  # what is still buffered: its failure is caught here too
    except BrokenPipeError:  # the reader went away (| head): stop quietly
        _stdout_to_devnull()
        return EXIT_BROKEN_PIPE
    except OSError as exc:  # stdout could not be written (a full disk behind ">")
        _stdout_to_devnull()
        print(
            f"amoeba-bullet: error: cannot write the output ({exc.strerror or exc})",
            file=sys.stderr,
        )
        return 2
    return code


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    try:
        args, extra = parser.parse_known_args(argv)
        if extra:  # reported by the command's own parser, so the line names the command
            _command_parser(parser, args).error(f"unrecognized arguments: {' '.join(extra)}")
    except SystemExit as exc:  # --help, or a usage error already printed: return its code
        return exc.code if isinstance(exc.code, int) else int(exc.code is not None)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    name = " ".join(filter(None, (args.command, getattr(args, "scene_command", None))))
    try:
        return int(args.func(args) or 0)
    except UserInputError as exc:
        print(f"amoeba-bullet {name}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        raise
    except OSError as exc:  # the file system refused: permission, no such folder, disk full
        print(f"amoeba-bullet {name}: error: {os_error_line(exc)}", file=sys.stderr)
        _flush_stdout_or_drop()
        return 2
    except KeyboardInterrupt:
        print(f"amoeba-bullet {name}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
