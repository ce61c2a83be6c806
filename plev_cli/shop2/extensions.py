"""Domain-specific Python extensions: functions a domain's Lisp may call by name, for what a
Lisp helper cannot express.

Only the user loads Python, never a domain file: a module named on the command line
(``plev find-plans --extensions my_ext.py`` or ``--extensions package.module:attr``) or an
installed package's entry point in the group ``plev.extensions``.  The object found there (the
module's ``plev_extensions`` attribute when no ``:attr`` is given) is either

* a function taking an :class:`ExtensionRegistry`, which calls ``registry.register(...)``, or
* a mapping from Lisp names to Python functions.

An extension function receives Lisp values (symbols as upper-case ``str``, strings as
``LispString``, lists as tuples, NIL as ``()``, numbers) and returns one.  It must not shadow a
whitelisted function or a special form.
"""

from __future__ import annotations

import importlib
import importlib.machinery
import importlib.util
import os
import sys
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from types import ModuleType

from plev_cli.errors import PlevError
from plev_cli.shop2.lisp import whitelist as lisp
from plev_cli.shop2.lisp.compile import FORMS

ENTRY_POINT_GROUP = "plev.extensions"
DEFAULT_ATTRIBUTE = "plev_extensions"


class ExtensionError(PlevError):
    """An extension cannot be loaded or registers something it may not."""


class ExtensionRegistry:
    """Lisp name (upper case) → Python function, filled by extension modules."""

    def __init__(self) -> None:
        self._functions: dict[str, Callable[..., object]] = {}

    def register(self, name: str, function: Callable[..., object] | None = None) -> Callable[..., object]:
        """``registry.register("DISTANCE", fn)``, or as a decorator ``@registry.register("DISTANCE")``."""
        if function is None:
            def decorate(fn: Callable[..., object]) -> Callable[..., object]:
                self.register(name, fn)
                return fn
            return decorate
        key = name.upper()
        if not callable(function):
            raise ExtensionError(f"extension {key}: {function!r} is not callable")
        if key in lisp.FUNCTIONS or key in lisp.HIGHER_ORDER or key in FORMS:
            raise ExtensionError(f"extension {key}: the name belongs to plev's Lisp and cannot be replaced")
        if key in self._functions and self._functions[key] is not function:
            raise ExtensionError(f"extension {key} is registered twice")
        self._functions[key] = function
        return function

    @property
    def functions(self) -> Mapping[str, Callable[..., object]]:
        """What is registered (read-only view)."""
        return dict(self._functions)


def load_extensions(specs: Iterable[str], use_entry_points: bool = True) -> ExtensionRegistry:
    """A registry with the installed entry points (if ``use_entry_points``) and then each of
    ``specs`` (a ``.py`` file, a module, or ``module:attr``) registered in order."""
    registry = ExtensionRegistry()
    if use_entry_points and _group_may_exist():
        # importlib.metadata only here: importing it (with email, zipfile, csv...) costs a start
        # 0.04-0.06 s, and most runs have no extension installed (_group_may_exist says so cheaply)
        from importlib.metadata import entry_points  # lazy: see the comment above
        for point in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda p: p.name):
            try:
                target = point.load()
            except Exception as e:   # an installed package that fails to import: report it, one line
                raise ExtensionError(f"entry point {point.name} of {ENTRY_POINT_GROUP}: cannot be loaded: {e}") from None
            install(registry, target, f"entry point {point.name}")
    for spec in specs:
        install(registry, _target(spec), spec)
    return registry


def _group_may_exist() -> bool:
    """False only when no installed distribution can declare an entry point of the group: every
    ``sys.path`` entry is a folder (or missing) whose ``*.dist-info``/``*.egg-info`` metadata never
    names the group, and no import hook other than the standard path finder lists distributions
    (what ``importlib.metadata.entry_points`` would search).  True whenever unsure."""
    for finder in sys.meta_path:
        if hasattr(finder, "find_distributions") and finder is not importlib.machinery.PathFinder:
            return True
    for entry in sys.path:
        folder = str(entry) or "."
        if os.path.isfile(folder) or folder.lower().endswith(".egg"):
            return True     # a zip archive or an egg may hold distributions: let importlib.metadata look
        try:
            names = os.listdir(folder)
        except OSError:
            continue        # a missing or unreadable folder holds no distribution for importlib.metadata either
        for name in names:
            if name.lower().endswith((".dist-info", ".egg-info")) and _declares_group(os.path.join(folder, name)):
                return True
    return False


def _declares_group(metadata: str) -> bool:
    """Whether a distribution's ``entry_points.txt`` may name the group (a plain text search: a
    false positive only costs the full look-up)."""
    try:
        with open(os.path.join(metadata, "entry_points.txt"), encoding="utf-8", errors="replace") as f:
            return ENTRY_POINT_GROUP in f.read()
    except OSError:
        return False


def install(registry: ExtensionRegistry, target: object, origin: str) -> None:
    """Register what ``target`` (a setup function or a mapping) provides."""
    if isinstance(target, Mapping):
        for name, function in target.items():
            if not isinstance(name, str):
                raise ExtensionError(f"{origin}: extension names must be strings, got {name!r}")
            registry.register(name, function)
    elif callable(target):
        try:
            target(registry)
        except ExtensionError:
            raise
        except Exception as e:   # the user's setup function may fail in any way; one line, no traceback
            raise ExtensionError(f"{origin}: calling it with the registry failed: {type(e).__name__}: {e}") from None
    else:
        raise ExtensionError(f"{origin}: expected a function taking the registry or a mapping of names to "
                             f"functions, got {type(target).__name__}")


def _target(spec: str) -> object:
    module_part, _, attribute = spec.partition(":")
    if module_part.endswith(".py") or Path(module_part).is_file():
        module = _module_from_file(Path(module_part), spec)
    else:
        try:
            module = importlib.import_module(module_part)
        except Exception as e:   # the user's module may fail in any way; one line, no traceback
            raise ExtensionError(f"{spec}: cannot import module {module_part}: {e}") from None
    name = attribute or DEFAULT_ATTRIBUTE
    if not hasattr(module, name):
        raise ExtensionError(f"{spec}: module {module_part} has no attribute {name}")
    return getattr(module, name)


def _module_from_file(path: Path, spec: str) -> ModuleType:
    if not path.is_file():
        raise ExtensionError(f"{spec}: no such file")
    module_spec = importlib.util.spec_from_file_location(f"plev_extension_{path.stem}", path)
    if module_spec is None or module_spec.loader is None:
        raise ExtensionError(f"{spec}: not a Python module")
    module = importlib.util.module_from_spec(module_spec)
    try:
        module_spec.loader.exec_module(module)
    except Exception as e:   # the user's module may fail in any way; one line, no traceback
        raise ExtensionError(f"{spec}: cannot load: {type(e).__name__}: {e}") from None
    return module
