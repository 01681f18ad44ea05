"""How a `simba` run ends: exit codes, SIGTERM raised as `Terminated`, Ctrl-C, and the typed errors of the library
turned into one message each (with the traceback under --debug). `cli.main` runs its app through `run_app`.

Exit codes: 0 ok; 1 the job ran but did not succeed (no plan found, a check failed); 2 bad input;
130 interrupted (SIGINT, Ctrl-C); 143 terminated (SIGTERM).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import traceback

from rich.console import Console

from simba_cli.errors import CheckError, FormulaError, SimbaError, SpecError, Terminated

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_TERMINATED = 0, 1, 2, 130, 143


def console(stderr: bool) -> Console:
    """Stdout or stderr (looked up when printing, so redirection works); piped output gets 120 columns
    (COLUMNS overrides) so tables stay readable in logs and files."""
    stream = sys.stderr if stderr else sys.stdout
    width = None if stream.isatty() or "COLUMNS" in os.environ else 120
    return Console(stderr=stderr, width=width)


err = console(stderr=True)


class Session:
    """The flags of the current run: `--debug`, and whether SIGTERM arrived (so that a SIGTERM another library
    turned into its own error still exits 143)."""

    debug = False
    terminated = False


def run_app(app, argv: list[str] | None) -> int:
    """Run a typer app and map errors to messages and exit codes.

    Typer runs in standalone mode, so its own usage errors (an unknown command or option, a bad value) are
    printed by typer and exit 2 whatever its version; our typed errors come out of the command and are
    turned into one message here. SIGTERM raises `Terminated`, handled as Ctrl-C is (every output is
    written atomically, so nothing is half-written) but exiting 143. `--debug` may follow the command too."""
    Session.debug = False
    Session.terminated = False
    previous = _on_sigterm()
    args = list(sys.argv[1:] if argv is None else argv)
    if "--debug" in args[1:]:  # `simba plan FILE --debug` as well as `simba --debug plan FILE`
        args = ["--debug", *(a for a in args if a != "--debug")]
    try:
        app(args=args, prog_name="simba")
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (EXIT_OK if exc.code is None else EXIT_BAD_INPUT)
        stop = _interrupt_of(exc) if code == EXIT_INTERRUPTED else None
        return code if stop is None else _stopped(stop)
    except KeyboardInterrupt as exc:
        return _stopped(exc)
    except (SpecError, FormulaError) as exc:
        _report(exc)
        return EXIT_BAD_INPUT
    except CheckError as exc:
        _report(exc)
        return EXIT_FAILED
    except SimbaError as exc:
        _report(exc)
        return EXIT_BAD_INPUT
    except Exception as exc:
        # numpy can turn an exception raised inside one of its calls into its own (a SIGTERM during np.unique
        # on structured arrays became "TypeError: Cannot compare structured arrays"): a signal still ends the
        # run as a signal; anything else is a bug and keeps its traceback.
        stop = _interrupt_of(exc) or (Terminated("SIGTERM") if Session.terminated else None)
        if stop is None:
            raise
        return _stopped(stop)
    finally:
        if previous is not _NOT_INSTALLED:
            signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)
    return EXIT_OK


_NOT_INSTALLED = object()


def _on_sigterm():
    """Make SIGTERM raise `Terminated` (main thread only); returns the handler to restore (None: one installed
    outside Python), or _NOT_INSTALLED."""
    if threading.current_thread() is not threading.main_thread():
        return _NOT_INSTALLED

    def terminate(_signum, _frame):
        Session.terminated = True
        raise Terminated("SIGTERM")

    return signal.signal(signal.SIGTERM, terminate)


def _interrupt_of(exc: BaseException | None) -> BaseException | None:
    """The KeyboardInterrupt behind typer's Exit(130), if that is what it is."""
    seen = 0
    while exc is not None and seen < 8:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        exc = exc.__cause__ or exc.__context__
        seen += 1
    return None


def _stopped(exc: BaseException) -> int:
    """'interrupted' and 130 for Ctrl-C; 'terminated' and 143 for SIGTERM (ours, or the bench's, which raises a
    KeyboardInterrupt naming it)."""
    terminated = isinstance(exc, Terminated) or "SIGTERM" in str(exc)
    if Session.debug:
        traceback.print_exception(exc)
    err.print("terminated" if terminated else "interrupted", highlight=False)
    return EXIT_TERMINATED if terminated else EXIT_INTERRUPTED


def _report(exc: BaseException) -> None:
    if Session.debug:
        traceback.print_exception(exc)
    err.print(f"error: {exc}", highlight=False, markup=False, soft_wrap=True)
