"""The `dnekit` command: the grammar (`dnekit.commands.parser`) bound to the actions
(`dnekit.commands.actions`, and the app's `dnekit.app.launch.run_app`).

The measuring commands share the batch layer (`dnekit.commands.batch`) with the app and the
workflow's scripts. Every command computes all its meshes before it writes anything, and
writes its tables atomically: a bad file stops the command with a one-line message and no
output, or, with --keep-going, is reported while the good files' rows are still written
(exit status 1).
"""

from __future__ import annotations

import atexit
import os
import signal
import sys
import warnings

from .commands import actions
from .commands.arguments import check_arguments
from .commands.batch import per_vertex_names  # noqa: F401  (where callers have always found it)
from .commands.parser import build_parser
from .errors import DnekitError

# The grammar, where tests and callers have always found it.
_parser = build_parser


def action_of(args):
    """The function that runs the parsed command (its grammar names it: `args.action`)."""
    if args.action == "run_app":  # the app's layer is above the commands'
        from .app.launch import run_app

        return run_app
    return getattr(actions, args.action)


class Terminated(BaseException):
    """SIGTERM, raised like Ctrl-C so that every temporary file and worker is cleaned up."""


_MAIN_PROCESS = os.getpid()


def _terminate(signum, frame):
    # A worker forked before it set up its own handlers ends at once, quietly.
    if os.getpid() != _MAIN_PROCESS:
        os._exit(128 + signum)
    raise Terminated


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    # The words of the command, for a run record (--record).
    args.command_words = list(sys.argv[1:] if argv is None else argv)
    if not hasattr(args, "action"):
        parser.print_help()
        return 2
    global _MAIN_PROCESS
    _MAIN_PROCESS = os.getpid()
    previous = signal.signal(signal.SIGTERM, _terminate)
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = _one_line_warning
        try:
            check_arguments(args)
            return action_of(args)(args)
        except KeyboardInterrupt:
            print("dnekit: interrupted; nothing was written", file=sys.stderr)
            return 130
        except Terminated:
            print("dnekit: terminated; nothing was written", file=sys.stderr)
            return 143
        except DnekitError as error:
            if args.debug:
                raise
            print(f"dnekit: error: {error}", file=sys.stderr)
            return 1
        except OSError as error:
            if args.debug:
                raise
            where = f"{error.filename}: " if error.filename else ""
            print(f"dnekit: error: {where}{error.strerror or error}", file=sys.stderr)
            return 1
        finally:
            signal.signal(signal.SIGTERM, previous)


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    print(f"dnekit: warning: {message}", file=sys.stderr)


def run() -> None:
    """The `dnekit` command: `main`, then an exit that skips the interpreter's teardown.

    Once the output is flushed and the exit handlers have run, that teardown only frees
    memory the operating system takes back anyway, object by object; with numba's type
    registries loaded it takes about a tenth of a short command (docs/performance.md).
    An exception leaves by the normal way, with its traceback.
    """
    code = main()
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except OSError:
        sys.exit(code)  # a closed pipe: let the interpreter report it as usual
    # The exit handlers (numba's, logging's, ...) as at a normal exit; every file of ours is
    # closed by then (written atomically), so nothing else is left to flush.
    atexit._run_exitfuncs()
    os._exit(code)


if __name__ == "__main__":
    run()
