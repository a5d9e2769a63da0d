"""One error style for the rockboost command lines: one line, one exit status.

:func:`guarded` runs a command line's body and turns what it raises into one line on
stderr, ``<prog>: error: <what, naming the file, key or value and what is valid>``, and
an exit status: 2 for a usage error (a bad option or scene value: :class:`UsageError`,
:class:`~dem.effects.base.SceneError`, :class:`ValueError`), 1 for an error of the work
(a stopped run, a damaged or unwritable file, anything else), 130 when interrupted
(Ctrl-C).  ``python -m dem``, ``python -m validation`` and ``python -m paper_figures`` use
it.  Set ``ROCKBOOST_TRACEBACK=1`` to see the traceback of an unexpected error.

Examples
--------
>>> def body() -> int:
...     raise UsageError("--workers = 0: valid range [1, 64]")
>>> import contextlib, io
>>> with contextlib.redirect_stderr(io.StringIO()) as err:
...     status = guarded("python -m x", body)
>>> status, err.getvalue().strip()
(2, 'python -m x: error: --workers = 0: valid range [1, 64]')
"""

from __future__ import annotations

import os
import sys
import traceback
from collections.abc import Callable

from dem.effects.base import SceneError

__all__ = ["EXIT_ERROR", "EXIT_INTERRUPTED", "EXIT_USAGE", "UsageError", "guarded", "one_line"]

#: exit status of a usage error (bad option, bad scene value)
EXIT_USAGE = 2
#: exit status of an error of the work (stopped run, damaged or unwritable file)
EXIT_ERROR = 1
#: exit status when interrupted (128 + SIGINT)
EXIT_INTERRUPTED = 130


class UsageError(ValueError):
    """A command-line option is invalid; the message names it and what is valid."""


def one_line(err: BaseException) -> str:
    """The error's message on one line (its type name when it has none).

    Examples
    --------
    >>> one_line(KeyError("seed"))
    "KeyError: 'seed'"
    >>> one_line(ValueError("x = 1: valid range [2, 3]"))
    'x = 1: valid range [2, 3]'
    """
    text = " ".join(str(err).split())
    if isinstance(err, ValueError | SceneError | OSError | RuntimeError) and text:
        if isinstance(err, OSError) and err.filename and str(err.filename) not in text:
            return f"{err.filename}: {err.strerror or text}"
        return text
    return f"{type(err).__name__}: {text}" if text else type(err).__name__


def guarded(prog: str, body: Callable[[], int],
            on_interrupt: Callable[[KeyboardInterrupt], str] | None = None) -> int:
    """Run ``body()`` and return its exit status, or report what it raised in one line.

    Parameters
    ----------
    prog : str
        The command, e.g. ``"python -m dem"`` (starts the line).
    body : callable
        The command line's work; returns its exit status.
    on_interrupt : callable, optional
        Gives the text printed on Ctrl-C (e.g. the command that resumes).

    Returns
    -------
    int
        ``body()``'s status, or 2 (usage), 1 (error), 130 (interrupted).

    Examples
    --------
    >>> guarded("python -m x", lambda: 0)
    0
    """
    from dem.io import OutputError

    def run_errors() -> tuple[type[BaseException], ...]:
        # SimulationError comes from the engine, imported only by commands that run (it
        # pulls in Numba): when the engine is not loaded, nothing can have raised one
        engine = sys.modules.get("dem.engine")
        return (OutputError, OSError) + ((engine.SimulationError,) if engine else ())

    try:
        return body()
    except KeyboardInterrupt as err:
        text = on_interrupt(err) if on_interrupt is not None else "interrupted"
        print(f"{prog}: {text}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (UsageError, SceneError) as err:
        print(f"{prog}: error: {one_line(err)}", file=sys.stderr)
        return EXIT_USAGE
    except run_errors() as err:
        print(f"{prog}: error: {one_line(err)}", file=sys.stderr)
        return EXIT_ERROR
    except ValueError as err:
        print(f"{prog}: error: {one_line(err)}", file=sys.stderr)
        return EXIT_USAGE
    except Exception as err:
        if os.environ.get("ROCKBOOST_TRACEBACK"):
            traceback.print_exc()
        print(f"{prog}: error: {one_line(err)} (unexpected; ROCKBOOST_TRACEBACK=1 shows where)",
              file=sys.stderr)
        return EXIT_ERROR
