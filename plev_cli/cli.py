"""The thin command-line layer: a click group, one error style, the command registry.

Every user error is one line on stderr and exit status 2: ``plev: error: …`` for a mistake in the
command line (click's usage errors included), ``file:line:col: …`` for a mistake inside a file.

A command's module is imported only when that command runs (``plev --help`` lists every command from
the registry, ``plev_cli.commands.COMMANDS``, without importing any): ``plev --version``, ``plev
problems`` and ``plev find-plans`` never load numpy, the simulator or matplotlib.
"""

from __future__ import annotations

import errno
import importlib
import io
import os
import sys
import threading
from collections.abc import Iterator, MutableMapping, Sequence
from typing import Any

import click

from plev_cli import __version__
from plev_cli.commands import COMMANDS
from plev_cli.commands.common import NORMAL, QUIET, VERBOSE, domain_output, error_text, print_error
from plev_cli.errors import PlevError

USAGE_ERROR = 2
BROKEN_PIPE = 128 + 13   # the shell's status of a process that SIGPIPE ended: what `plev problems | head -2` ends with


def _usage_text(error: click.ClickException) -> str:
    """Click's message on one line, with where to find the usage."""
    if isinstance(error, click.BadParameter) and not isinstance(error, click.MissingParameter) \
            and error.param is not None and error.param.opts:
        message = f"{error.param.opts[0]}: {error.message}"  # the option's name, as a PlevError names it
    else:
        message = error.format_message()
    message = " ".join(message.split())
    ctx = getattr(error, "ctx", None)
    hint = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
    return f"plev: error: {message}{hint}"


class ClosedOutput(io.TextIOBase):
    """Standard output when the process was started with it closed: writing is an EBADF error."""

    def writable(self) -> bool:
        return True

    def write(self, text: str) -> int:
        raise OSError(errno.EBADF, "standard output is closed")

    def flush(self) -> None:
        return None

    def isatty(self) -> bool:
        return False


def _os_error_text(error: OSError) -> str:
    """An operating-system error the command did not expect (a path component over 255 characters, a
    full disk, a closed stdout), as plev's one line: what failed and, when known, on which file."""
    what = error.strerror or str(error)
    if error.filename is not None:
        return f"plev: error: {error.filename}: {what}"
    if error.errno in (errno.ENOSPC, errno.EIO, errno.EBADF):
        return f"plev: error: cannot write the output: {what}"
    return f"plev: error: {what}"


def _quiet_stdout() -> None:
    """Point stdout at /dev/null so that the interpreter's last flush of a broken or full stdout is silent."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, io.UnsupportedOperation):
        sys.stdout = ClosedOutput()   # no descriptor (closed, or a test's capture): nothing to flush later
        return


class LazyCommands(MutableMapping[str, click.Command]):
    """The registry's commands by name; a command's module is imported the first time it is looked up."""

    def __init__(self) -> None:
        self._loaded: dict[str, click.Command] = {}

    def __getitem__(self, name: str) -> click.Command:
        if name not in self._loaded:
            entry = COMMANDS[name]  # KeyError: no such command
            module = importlib.import_module(f"plev_cli.commands.{entry.module}")
            self._loaded[name] = _with_verbosity(getattr(module, entry.attr))
        return self._loaded[name]

    def __setitem__(self, name: str, command: click.Command) -> None:
        raise TypeError(f"plev's commands are registered in plev_cli.commands.COMMANDS, not added ({name})")

    def __delitem__(self, name: str) -> None:
        raise TypeError(f"plev's commands are registered in plev_cli.commands.COMMANDS ({name})")

    def __iter__(self) -> Iterator[str]:
        return iter(COMMANDS)

    def __len__(self) -> int:
        return len(COMMANDS)


def _set_verbosity(level: int) -> Any:
    def callback(ctx: click.Context, _param: click.Parameter, given: bool) -> None:
        if given:
            obj = ctx.find_object(dict)
            if obj is not None:
                if obj.get("verbosity", NORMAL) not in (NORMAL, level):
                    raise click.UsageError("-v and -q exclude each other")
                obj["verbosity"] = level
    return callback


def _with_verbosity(command: click.Command) -> click.Command:
    """-v and -q accepted after the subcommand too (``plev evaluate -v``), as on the group."""
    commands = [command] + (list(command.commands.values()) if isinstance(command, click.Group) else [])
    for one in commands:
        if any(isinstance(p, click.Option) and "--verbose" in p.opts for p in one.params):
            continue
        one.params.append(click.Option(["-v", "--verbose"], is_flag=True, expose_value=False, is_eager=True,
                                       callback=_set_verbosity(VERBOSE), help="The same as plev -v."))
        one.params.append(click.Option(["-q", "--quiet"], is_flag=True, expose_value=False, is_eager=True,
                                       callback=_set_verbosity(QUIET), help="The same as plev -q."))
    return command


def _unraisable(event: Any) -> None:
    """Python's hook for an exception it cannot raise (in a finalizer): a search that ran out of memory or
    depth leaves generators whose closing runs out again, which plev has already said in its one line, so
    those are dropped; anything else is a bug and is printed as Python prints it."""
    if isinstance(event.exc_value, (MemoryError, RecursionError)):
        return
    sys.__unraisablehook__(event)


def _thread_exception(args: Any) -> None:
    """Python's hook for an exception that ends a thread: plev's threads hand theirs to the thread that
    waits for them, so one that escapes is a thread that ran out of memory or depth even for that (the
    command then says so in its line); anything else is printed as Python prints it."""
    if isinstance(args.exc_value, (MemoryError, RecursionError)):
        return
    threading.__excepthook__(args)


class PlevGroup(click.Group):
    """Turns every user error into one line on stderr and exit status 2; its commands are the registry's."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.commands = LazyCommands()

    def main(self, args: Sequence[str] | None = None, prog_name: str | None = None,
             complete_var: str | None = None, standalone_mode: bool = True, **extra: Any) -> Any:
        if sys.stdout is None:   # started with stdout closed (`plev problems >&-`): say so when something is printed
            sys.stdout = ClosedOutput()
        sys.unraisablehook = _unraisable   # for the process: finalizers also run after main() returns
        threading.excepthook = _thread_exception
        try:
            status = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
            sys.stdout.flush()   # a full or broken stdout is reported here, not at the interpreter's exit
        except BrokenPipeError:
            _quiet_stdout()
            sys.exit(BROKEN_PIPE)
        except OSError as e:
            print_error(_os_error_text(e))
            _quiet_stdout()
            sys.exit(USAGE_ERROR)
        except click.exceptions.NoArgsIsHelpError as e:
            e.show()  # a bare 'plev' or 'plev txx': the help text, as click shows it
            sys.exit(USAGE_ERROR)
        except click.ClickException as e:
            print_error(_usage_text(e))
            sys.exit(USAGE_ERROR if isinstance(e, click.UsageError) else e.exit_code)
        except click.Abort:
            print_error("plev: error: aborted")
            sys.exit(1)
        if not standalone_mode:
            return status
        sys.exit(status if isinstance(status, int) else 0)

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        """The commands and their short help, as click lists them, read from the registry alone."""
        listed = [click.Command(name, help=COMMANDS[name].summary) for name in self.list_commands(ctx)]
        limit = formatter.width - 6 - max(len(c.name or "") for c in listed)
        with formatter.section("Commands"):
            formatter.write_dl([(c.name or "", c.get_short_help_str(limit)) for c in listed])

    def invoke(self, ctx: click.Context) -> Any:
        try:
            with domain_output(bool(ctx.params.get("quiet"))):   # -q silences what domain files print
                return super().invoke(ctx)
        except PlevError as e:
            print_error(error_text(e))
            sys.exit(USAGE_ERROR)
        except MemoryError:   # the address space is full (ulimit -v): what a domain asked for, one line
            print_error("plev: error: out of memory (does the domain's search or data grow without end?)")
            sys.exit(USAGE_ERROR)
        except BrokenPipeError:   # before click's own handler, which would exit 1
            _quiet_stdout()
            sys.exit(BROKEN_PIPE)


@click.group("plev", cls=PlevGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="plev")
@click.option("-v", "--verbose", "verbose", is_flag=True, help="Also print notes (ignored forms, limits, sources).")
@click.option("-q", "--quiet", "quiet", is_flag=True, help="Print nothing on stderr but errors.")
@click.pass_context
def main(ctx: click.Context, verbose: bool, quiet: bool) -> None:
    """plev — the Plan Evaluator: choose the plan that finishes soonest.

    \b
    Examples:
      plev problems
      plev plan --problem door
      plev evaluate --problem door --metric parallel
      plev execute --sim --problem door
      plev find-plans basic basic --which all
      plev init --domain basic
      plev docs executor
    """
    if verbose and quiet:
        raise click.UsageError("-v and -q exclude each other")
    ctx.obj = {"verbosity": VERBOSE if verbose else QUIET if quiet else NORMAL}

