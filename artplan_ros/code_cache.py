# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Answers computed from the package's code, kept like bytecode: one JSON file per question.

Some start-up answers need heavy imports only to read declarations: which
parameters each node declares (bringup, graph.run_graph: every node module,
about 0.7 s), the recognizer's ART keywords (numba, before the node could
create its services) or the experiment's initiated network (numba and CCS in the
CLI before the graph could start). `cached(name, compute, inputs)` keeps compute()'s
JSON answer in `artplan_ros/__pycache__/<name>-<key>.json`, the key made of the size
and modification time of every module of the package, the Python version and the
`inputs` (a text naming whatever else the answer depends on), so any change to the
code gives a new key and a new answer; only the newest key of a name is kept.
`cached_bytes` does the same for bytes (a figure's PNG, plots.phase_png), and
`table`/`add_to_table` keep one JSON table of answers per key (a scenario's shortest
path length per scenario, core/shortest.py) that grows as answers are computed. A
read-only install has no cache and the same answers. Only the standard library here.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
import sys
from typing import Any, Callable

_KEY: list[str] = []


def key_of(package: Path) -> str | None:
    """Return the key of the .py files under `package` as they are now (None: unreadable)."""
    h = hashlib.sha256(sys.version.encode())
    try:
        for f in sorted(package.rglob('*.py')):
            st = f.stat()
            h.update(f'{f.relative_to(package)} {st.st_size} {st.st_mtime_ns}\n'.encode())
    except OSError:
        return None
    return h.hexdigest()[:20]


def code_key() -> str | None:
    """Return the key of this package's code (computed once per process)."""
    if not _KEY:
        key = key_of(Path(__file__).resolve().parent)
        if key is None:
            return None
        _KEY.append(key)
    return _KEY[0]


def _path(name: str, inputs: str, suffix: str) -> Path | None:
    """Return the file of `name`'s answer for this code and `inputs` (None: no code key)."""
    key = code_key()
    if key is None:
        return None
    if inputs:
        key = f'{key}-{hashlib.sha256(inputs.encode()).hexdigest()[:16]}'
    return Path(__file__).resolve().parent / '__pycache__' / f'{name}-{key}{suffix}'


def _keep(path: Path | None, name: str, suffix: str, data: bytes) -> None:
    """Write `data` as `path` atomically, dropping `name`'s older answers (no cache: nothing)."""
    if path is None:
        return
    try:
        path.parent.mkdir(exist_ok=True)
        for old in path.parent.glob(f'{name}-*{suffix}'):      # answers for older code
            old.unlink(missing_ok=True)
        tmp = path.with_suffix(f'.{os.getpid()}.tmp')
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except OSError:
        pass                        # a read-only install: no cache, the same answer


def cached(name: str, compute: Callable[[], Any], inputs: str = '') -> Any:
    """Return compute()'s answer (JSON data) for the code as it is, from the cache if there."""
    path = _path(name, inputs, '.json')
    if path is not None:
        try:
            return json.loads(path.read_text(encoding='utf-8'))
        except (OSError, ValueError):
            pass
    value = compute()
    _keep(path, name, '.json', json.dumps(value).encode('utf-8'))
    return value


def cached_bytes(name: str, compute: Callable[[], bytes], inputs: str, check: Callable[
        [bytes], bool] = bool) -> bytes:
    """
    Return compute()'s bytes for the code as it is and `inputs`, from the cache if there.

    `check(data)`: whether a cached file is whole (a file cut short is computed again).
    """
    data = kept_bytes(name, inputs, check)
    if data is None:
        data = compute()
        _keep(_path(name, inputs, '.bin'), name, '.bin', data)
    return data


def kept_bytes(name: str, inputs: str, check: Callable[[bytes], bool] = bool) -> bytes | None:
    """Return cached_bytes()'s kept bytes for the code as it is and `inputs`; None: none kept."""
    path = _path(name, inputs, '.bin')
    if path is None:
        return None
    try:
        data = path.read_bytes()
    except OSError:
        return None
    return data if check(data) else None


def bytes_file(name: str, inputs: str) -> Path | None:
    """Return the file cached_bytes() keeps `name`'s bytes for `inputs` in (None: no cache)."""
    return _path(name, inputs, '.bin')


def installed(package: str) -> str:
    """
    Return where `package` is installed and its __init__'s size and time, without importing it.

    A key part for an answer computed with the package (importlib.metadata's version()
    read every installed distribution's metadata: 0.05-0.1 s of the CLI's start).
    """
    import importlib.util

    spec = importlib.util.find_spec(package)
    if spec is None or not spec.origin:
        return 'missing'
    return file_text(spec.origin)


def file_text(path: str | Path) -> str:
    """Return a text naming a file as it is now: its path, size and modification time."""
    try:
        st = os.stat(path)
    except OSError:
        return f'{path} missing'
    return f'{path} {st.st_size} {st.st_mtime_ns}'


#: entries a table keeps at most: beyond that it starts again from the entries added
TABLE_LIMIT = 100_000


def table(name: str) -> dict[str, Any]:
    """Return the table `name` kept for the code as it is ({} when there is none)."""
    path = _path(name, '', '.json')
    if path is None:
        return {}
    try:
        doc = json.loads(path.read_text(encoding='utf-8'))
    except (OSError, ValueError):
        return {}
    return doc if isinstance(doc, dict) else {}


def add_to_table(name: str, entries: dict[str, Any]) -> None:
    """
    Add `entries` to the table `name` (written atomically; a full table starts again).

    Two processes adding at once: the last write wins and the other's entries are
    computed again when next needed, so a table only ever holds right answers.
    """
    path = _path(name, '', '.json')
    if path is None or not entries:
        return
    merged = {**table(name), **entries}
    if len(merged) > TABLE_LIMIT:
        merged = dict(entries)
    _keep(path, name, '.json', json.dumps(merged, sort_keys=True).encode('utf-8'))
