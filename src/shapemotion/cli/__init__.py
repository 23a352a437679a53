"""The ``shapemotion`` command line.

Exit codes: 0 done; 1 something collided and ``--fail-on-collision`` was given (or
``optimize`` found nothing feasible); 2 bad input (one ``error:`` line on stderr,
nothing written); 3 an internal error (a bug: one line, ``--debug`` shows the
traceback); 130 interrupted (Ctrl-C); 143 terminated (SIGTERM).
"""

from __future__ import annotations

import sys
import traceback

from shapemotion.cli.common import (
    EXIT_BAD_INPUT,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_OK,
    one_line,
    option_names,
)
from shapemotion.cli.parser import build_parser
from shapemotion.errors import InputError, UsageError

__all__ = ["build_parser", "main"]


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    debug = "--debug" in argv
    try:
        parser = build_parser()
        args, extra = parser.parse_known_args(argv)
        if extra:  # name the command: `shapemotion run: unrecognized arguments: b.toml`
            prog = (
                f"shapemotion {args.command}" if getattr(args, "command", None) else "shapemotion"
            )
            raise UsageError(f"{prog}: unrecognized arguments: {' '.join(extra)}")
        if not getattr(args, "func", None):
            parser.print_usage(sys.stderr)
            print(
                "error: shapemotion: a command is required (see shapemotion --help)",
                file=sys.stderr,
            )
            return EXIT_BAD_INPUT
        return args.func(args)
    except SystemExit as exc:  # --help and --version
        return int(exc.code or 0)
    except BrokenPipeError:  # e.g. `shapemotion check ... | head`: not an error
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except InputError as exc:
        if debug:
            traceback.print_exc()
        print(f"error: {option_names(one_line(exc))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:
        if debug:
            traceback.print_exc()
        print(
            f"error: internal error: {type(exc).__name__}: {one_line(exc)} "
            "(a bug in shapemotion: please report it; run again with --debug for the "
            "traceback)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL
