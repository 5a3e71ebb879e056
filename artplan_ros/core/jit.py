# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
numba's `njit`, with numba imported at the first call of a kernel instead of at import.

`from numba import njit` cost every importer of the ART modules numba's import (0.2 s of
CPU) before anything ran: the recognizer paid it before it could answer its first
classify, which on an empty network needs no kernel (art.ShadowedART learns a first
sample in numpy). `njit(**options)` here records the function (a `Kernel`); the first
call of any recorded kernel (`load_kernels`) imports numba, makes every recorded function
a numba dispatcher with its options (cache=True: the same cache files as before), and
puts the dispatchers in place of the records in the package's module namespaces, so
kernels that call each other are compiled against dispatchers, and the Python callers
call them directly from then on. Only the standard library until then.
"""

from __future__ import annotations

import functools
import sys
import threading
from typing import Any, Callable

#: every kernel recorded so far, in order
_KERNELS: list[Kernel] = []
_LOCK = threading.RLock()
#: the package whose modules' namespaces get the dispatchers (those that imported kernels)
_PACKAGE = __name__.split('.')[0] + '.'


class Kernel:
    """A function for numba, compiled (numba imported) at the first call of any kernel."""

    def __init__(self, func: Callable, options: dict[str, Any]) -> None:
        functools.update_wrapper(self, func)
        self.py_func = func
        self.options = options
        self.dispatcher = None

    def __call__(self, *args, **kwargs):
        if self.dispatcher is None or self.py_func.__globals__.get(self.__name__) is self:
            load_kernels()              # (a kernel of a module imported after the load: now)
        return self.dispatcher(*args, **kwargs)

    def __getattr__(self, name: str):
        """Anything else of numba's dispatcher (signatures, stats...), numba loaded."""
        if name.startswith('__') or name in ('py_func', 'options', 'dispatcher'):
            raise AttributeError(name)
        if self.dispatcher is None:
            load_kernels()
        return getattr(self.dispatcher, name)


def njit(*args, **options):
    """Return numba's decorator, deferred: used bare or with numba's options (see the module)."""
    if args and callable(args[0]) and len(args) == 1 and not options:
        return _record(args[0], {})

    def decorate(func: Callable) -> Kernel:
        return _record(func, options)
    return decorate


def _record(func: Callable, options: dict[str, Any]) -> Kernel:
    kernel = Kernel(func, options)
    with _LOCK:
        _KERNELS.append(kernel)
    return kernel


def loaded() -> bool:
    """Tell whether numba is in use (a kernel was called); recorded kernels have dispatchers."""
    return any(k.dispatcher is not None for k in _KERNELS)


def load_kernels() -> None:
    """Import numba, make every recorded kernel a dispatcher and put it in every namespace."""
    with _LOCK:
        waiting = [k for k in _KERNELS if k.dispatcher is None]
        if waiting:
            import numba

            for k in waiting:
                k.dispatcher = numba.njit(**k.options)(k.py_func)
        swap = {id(k): k.dispatcher for k in _KERNELS}
        spaces = [k.py_func.__globals__ for k in _KERNELS]
        spaces += [vars(m) for name, m in list(sys.modules.items())
                   if name.startswith(_PACKAGE) and m is not None]
        done: set[int] = set()
        for space in spaces:
            if id(space) in done:
                continue
            done.add(id(space))
            for name, value in list(space.items()):
                if isinstance(value, Kernel) and id(value) in swap:
                    space[name] = swap[id(value)]
