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

numba's cache keys a compiled function on its own file's time stamp only: a kernel that
calls or inlines a kernel of another file (`art._fit_compiled` calls CCS and the shadow
pass) kept the old code after that other file changed, silently. Unless the user chose
`NUMBA_CACHE_DIR` (numba's documented setting), the kernels are cached in a folder named
after the sources of every kernel module (`kernel_cache_dir`), so any change to one of them
compiles them all anew.
"""

from __future__ import annotations

import functools
import hashlib
import os
from pathlib import Path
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


def _kernel_modules(folder: Path):
    """Yield (path, source bytes) of the kernel modules in `folder` (those importing this one)."""
    for path in sorted(folder.glob('*.py')):
        text = path.read_bytes()
        if b'from .jit import' in text:
            yield path, text


def kernel_sources_digest(folder: Path) -> str:
    """Hash the sources of the kernel modules in `folder` (those importing this module)."""
    digest = hashlib.sha256()
    for path, text in _kernel_modules(folder):
        digest.update(path.name.encode() + b'\0' + text + b'\0')
    return digest.hexdigest()[:16]


def kernel_cache_dir() -> str | None:
    """Return the cache folder for these kernel sources (created), or None where none can be."""
    try:
        base = Path(os.environ.get('XDG_CACHE_HOME') or Path.home() / '.cache')
        folder = base / 'artplan_ros' / 'numba' / kernel_sources_digest(Path(__file__).parent)
        folder.mkdir(parents=True, exist_ok=True)
    except (OSError, RuntimeError):     # no home, read-only: numba's own place (__pycache__)
        return None
    return str(folder)


def warm_marker(core: Path | None = None) -> Path | None:
    """
    Return the file that says these kernels are in numba's cache (None: no cache folder).

    Named after what numba's cache files depend on: this folder's path, each kernel module's
    time stamp and size, Python's version and numba's install (core/warm_kernels.py).
    """
    folder = os.environ.get('NUMBA_CACHE_DIR') or kernel_cache_dir()
    if not folder:
        return None
    from ..code_cache import file_text, installed

    here = (core or Path(__file__).parent).resolve()
    key = hashlib.sha256(f'{here}\0{sys.version}\0{installed("numba")}'.encode())
    for path, _ in _kernel_modules(here):
        key.update(f'\0{file_text(path)}'.encode())
    return Path(folder) / f'warm-{key.hexdigest()[:16]}'


def mark_warm() -> None:
    """Write the marker of `warm_marker` (after every kernel was called once)."""
    marker = warm_marker()
    if marker is not None:
        try:
            marker.touch()
        except OSError:     # a read-only cache: the next start compiles apart again
            pass


def loaded() -> bool:
    """Tell whether numba is in use (a kernel was called); recorded kernels have dispatchers."""
    return any(k.dispatcher is not None for k in _KERNELS)


def load_kernels() -> None:
    """Import numba, make every recorded kernel a dispatcher and put it in every namespace."""
    with _LOCK:
        waiting = [k for k in _KERNELS if k.dispatcher is None]
        if waiting:
            if 'numba' not in sys.modules and not os.environ.get('NUMBA_CACHE_DIR'):
                folder = kernel_cache_dir()     # read by numba at its import
                if folder is not None:
                    os.environ['NUMBA_CACHE_DIR'] = folder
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
