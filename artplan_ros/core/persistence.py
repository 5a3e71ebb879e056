# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The knowledge file: the robot's experience (ART network + plan library + k) on disk.

Format (docs/knowledge-file.md): one UTF-8 JSON document
``{"format": "artplan-knowledge", "version": 1, "sha256": ..., "experience": {...}}``
where ``experience`` is `Experience.to_state()` with every numpy array written
as ``{"__ndarray__": dtype, "shape": [...], "base64": ...}`` (little-endian raw
bytes) and ``sha256`` is the hash of the canonical JSON of ``experience``.

Loading never executes code (json with NaN/Infinity and duplicate keys refused,
no pickle) and validates version, keys, types, shapes, dtypes, value ranges,
cross-consistency and the checksum; any refusal is a `KnowledgeFileError`
whose message names the file and the problem. Saving is atomic: a temporary
file in the same directory, flush + fsync, `os.replace`, fsync of the
directory, so a crash at any instant leaves the old file or the new one, whole.
Between full saves the recognizer appends one record per commit to the file's
journal `<file>.journal` (core/journal.py); every load applies it.
"""

from __future__ import annotations

import base64
import binascii
import hashlib
import json
import math
import os
from pathlib import Path
import re
import time
from typing import Any

import numpy as np

from .files import read_input_file

FORMAT_NAME = 'artplan-knowledge'
FORMAT_VERSION = 1
#: Largest knowledge file `load_knowledge` reads (a guard against a wrong path, e.g. a bag).
MAX_FILE_BYTES = 256 * 1024 * 1024
#: dtypes an array may have in the file (little-endian or byte-order-free only).
ALLOWED_DTYPES = ('<f8', '<f4', '<i8', '<i4', '|u1', '|b1')
_MAX_DIM = 1 << 24
_MAX_NDIM = 4

_EXPERIENCE_KEYS = {'format', 'episodes', 'art', 'plans', 'knowledge'}
_PLAN_KEYS = {'moves', 'total_reward', 'class_id', 'scenario', 'uses'}
_KNOWLEDGE_KEYS = {'reading', 'lengths'}
_READINGS = ('careful', 'printed')
_INT_KEY = re.compile(r'^(0|[1-9][0-9]{0,8})$')


class KnowledgeFileError(ValueError):
    """A knowledge file that cannot be loaded or saved; the message names the file and problem."""


class KnowledgeInUse(RuntimeError):
    """The knowledge file is locked by another run; the message names the other process."""


class KnowledgeNotSaved(RuntimeError):
    """A run's knowledge could not be saved: `FILE: OS ERROR; kept in FALLBACK` (run fails)."""


#: where a run keeps its experience when the knowledge file cannot be written
FALLBACK_NAME = 'knowledge.unsaved.json'


# ---------------------------------------------------------------------------
# encoding: state dict <-> JSON-able tree


def _encode(value: Any, where: str) -> Any:
    if isinstance(value, np.ndarray):
        arr = value
        if arr.dtype.kind == 'f':
            arr = arr.astype(arr.dtype.newbyteorder('<'), copy=False)
        elif arr.dtype.kind in 'iu' and arr.dtype.itemsize > 1:
            arr = arr.astype(arr.dtype.newbyteorder('<'), copy=False)
        if arr.dtype.str not in ALLOWED_DTYPES:
            raise KnowledgeFileError(f'{where}: cannot store an array of dtype {value.dtype}')
        return {'__ndarray__': arr.dtype.str, 'shape': [int(n) for n in arr.shape],
                'base64': base64.b64encode(np.ascontiguousarray(arr).tobytes()).decode('ascii')}
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise KnowledgeFileError(f'{where}: key {k!r} is not a string')
            if k == '__ndarray__':
                raise KnowledgeFileError(f"{where}: the key '__ndarray__' is reserved")
            out[k] = _encode(v, f'{where}.{k}')
        return out
    if isinstance(value, (list, tuple)):
        return [_encode(v, f'{where}[{i}]') for i, v in enumerate(value)]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        f = float(value)
        if not math.isfinite(f):
            raise KnowledgeFileError(f'{where}: cannot store the non-finite number {f}')
        return f
    if value is None or isinstance(value, str):
        return value
    raise KnowledgeFileError(f'{where}: cannot store a value of type {type(value).__name__}')


def _decode_array(node: dict, where: str) -> np.ndarray:
    if set(node) != {'__ndarray__', 'shape', 'base64'}:
        raise KnowledgeFileError(
            f'{where}: an array needs exactly the keys __ndarray__, shape, base64')
    dtype, shape, data = node['__ndarray__'], node['shape'], node['base64']
    if dtype not in ALLOWED_DTYPES:
        raise KnowledgeFileError(
            f"{where}: dtype {dtype!r} is not one of {', '.join(ALLOWED_DTYPES)}")
    if (not isinstance(shape, list) or len(shape) > _MAX_NDIM
            or not all(type(n) is int and 0 <= n <= _MAX_DIM for n in shape)):
        raise KnowledgeFileError(f'{where}: shape must be a list of at most {_MAX_NDIM} sizes '
                                 f'0..{_MAX_DIM}, got {shape!r}'[:300])
    if not isinstance(data, str):
        raise KnowledgeFileError(f'{where}: base64 must be a string')
    try:
        raw = base64.b64decode(data.encode('ascii'), validate=True)
    except (binascii.Error, ValueError, UnicodeEncodeError) as exc:
        raise KnowledgeFileError(f'{where}: bad base64 data ({exc})') from None
    dt = np.dtype(dtype)
    expected = dt.itemsize * int(np.prod(shape, dtype=np.int64))
    if len(raw) != expected:
        raise KnowledgeFileError(f'{where}: {len(raw)} bytes of data for shape {shape} and dtype '
                                 f'{dtype} (expected {expected})')
    arr = np.frombuffer(raw, dtype=dt).reshape(shape).astype(dt.newbyteorder('='))
    if dt == np.dtype('|b1') and raw and max(raw) > 1:
        raise KnowledgeFileError(f'{where}: a bool array holds a byte other than 0 or 1')
    if dt.kind == 'f' and not np.all(np.isfinite(arr)):
        raise KnowledgeFileError(f'{where}: array holds NaN or infinite values')
    return arr


def _decode(node: Any, where: str) -> Any:
    if isinstance(node, dict):
        if '__ndarray__' in node:
            return _decode_array(node, where)
        return {k: _decode(v, f'{where}.{k}') for k, v in node.items()}
    if isinstance(node, list):
        return [_decode(v, f'{where}[{i}]') for i, v in enumerate(node)]
    return node


def _canonical(tree: Any) -> bytes:
    return json.dumps(tree, sort_keys=True, separators=(',', ':'), ensure_ascii=True,
                      allow_nan=False).encode('ascii')


def _no_duplicates(pairs):
    out = {}
    for k, v in pairs:
        if k in out:
            raise KnowledgeFileError(f'duplicate key {k!r}')
        out[k] = v
    return out


def _no_constant(name):
    raise KnowledgeFileError(f'non-finite number {name} (not allowed)')


# ---------------------------------------------------------------------------
# validation of the experience state


def _int(v: Any, where: str, lo: int, hi: int | None = None) -> int:
    if type(v) is not int or v < lo or (hi is not None and v > hi):
        rng = f'{lo}..{hi}' if hi is not None else f'>= {lo}'
        raise KnowledgeFileError(f'{where}: expected an integer {rng}, got {v!r}'[:300])
    return v


def _keys(d: Any, expected: set, where: str, optional: set = frozenset()) -> None:
    if not isinstance(d, dict):
        raise KnowledgeFileError(f'{where}: expected a mapping, got {type(d).__name__}')
    missing = expected - set(d)
    extra = set(d) - expected - set(optional)
    if missing:
        raise KnowledgeFileError(f"{where}: missing key(s) {', '.join(sorted(missing))}")
    if extra:
        raise KnowledgeFileError(
            f"{where}: unknown key(s) {', '.join(sorted(map(repr, extra)))}"[:300])


def _class_key(k: str, where: str) -> int:
    if not _INT_KEY.match(k):
        raise KnowledgeFileError(f'{where}: key {k!r} is not a class number')
    return int(k)


def _check_plans(plans: Any, n_classes: int) -> None:
    if not isinstance(plans, dict):
        raise KnowledgeFileError('experience.plans: expected a mapping of class -> plan')
    for k, p in plans.items():
        where = f'experience.plans[{k!r}]'
        cid = _class_key(k, 'experience.plans')
        if cid >= n_classes:
            raise KnowledgeFileError(f'{where}: plan for class {cid} but the ART network has '
                                     f'only {n_classes} classes')
        _keys(p, _PLAN_KEYS, where)
        if _int(p['class_id'], f'{where}.class_id', 0) != cid:
            raise KnowledgeFileError(f"{where}.class_id is {p['class_id']}, not its key {cid}")
        _int(p['uses'], f'{where}.uses', 0)
        if not isinstance(p['scenario'], str):
            raise KnowledgeFileError(f'{where}.scenario: expected a string')
        tr = p['total_reward']
        if type(tr) not in (int, float) or not math.isfinite(tr):
            raise KnowledgeFileError(f'{where}.total_reward: expected a finite number, got {tr!r}')
        moves = p['moves']
        if not isinstance(moves, list) or not moves:
            raise KnowledgeFileError(
                f'{where}.moves: expected a non-empty list of [direction, distance]')
        for i, m in enumerate(moves):
            if not isinstance(m, list) or len(m) != 2:
                raise KnowledgeFileError(f'{where}.moves[{i}]: expected [direction, distance]')
            _int(m[0], f'{where}.moves[{i}] direction', 0, 3)
            _int(m[1], f'{where}.moves[{i}] distance', 1, 1 << 20)


def _check_knowledge(kn: Any, n_classes: int) -> None:
    _keys(kn, _KNOWLEDGE_KEYS, 'experience.knowledge')
    if kn['reading'] not in _READINGS:
        raise KnowledgeFileError(f"experience.knowledge.reading: {kn['reading']!r} is not one of "
                                 f"{', '.join(_READINGS)}"[:300])
    lengths = kn['lengths']
    if not isinstance(lengths, dict):
        raise KnowledgeFileError(
            'experience.knowledge.lengths: expected a mapping of class -> path lengths')
    for k, v in lengths.items():
        cid = _class_key(k, 'experience.knowledge.lengths')
        where = f'experience.knowledge.lengths[{k!r}]'
        if cid >= n_classes:
            raise KnowledgeFileError(f'{where}: history for class {cid} but the ART network has '
                                     f'only {n_classes} classes')
        if not isinstance(v, list) or not v:
            raise KnowledgeFileError(f'{where}: expected a non-empty list of path lengths')
        for i, x in enumerate(v):
            _int(x, f'{where}[{i}]', 1)


def _art_class():
    from .art import ShadowedART
    return ShadowedART


def _check_art(art: Any) -> int:
    """Validate the ART state through its own from_state + round trip; returns n_classes."""
    if not isinstance(art, dict):
        raise KnowledgeFileError('experience.art: expected a mapping')
    for where, arr in _arrays(art, 'experience.art'):
        if arr.dtype.kind == 'f' and arr.size and (arr.min() < -1e12 or arr.max() > 1e12):
            raise KnowledgeFileError(f'{where}: values out of range')
    checker = getattr(_art_class(), 'check_state', None)
    if checker is not None:
        try:
            checker(art)
        except KnowledgeFileError:
            raise
        except (ValueError, TypeError, KeyError, IndexError) as exc:
            raise KnowledgeFileError(f'experience.art: {exc}'[:500]) from None
    try:
        net = _art_class().from_state(art)
        n = int(net.n_classes)
        again = net.to_state()
    except (ValueError, TypeError, KeyError, IndexError, AttributeError, OverflowError) as exc:
        raise KnowledgeFileError(f'experience.art: not a valid ART network '
                                 f'({type(exc).__name__}: {exc})'[:500]) from None
    # keys the network added since the file was written (new parameters with defaults) are fine;
    # a key of the file the network does not know, or a value it would change, is not
    diff = first_difference(art, normalize_state(again, 'experience.art'), 'experience.art',
                            extra_ok=True)
    if diff is not None:
        raise KnowledgeFileError(f'experience.art: inconsistent network: {diff}'[:500])
    return n


def _arrays(tree: Any, where: str):
    if isinstance(tree, np.ndarray):
        yield where, tree
    elif isinstance(tree, dict):
        for k, v in tree.items():
            yield from _arrays(v, f'{where}.{k}')
    elif isinstance(tree, list):
        for i, v in enumerate(tree):
            yield from _arrays(v, f'{where}[{i}]')


def check_state(state: Any) -> None:
    """Validate an experience state dict (decoded arrays); KnowledgeFileError names the problem."""
    _keys(state, _EXPERIENCE_KEYS, 'experience', optional={'runs'})
    _int(state['format'], 'experience.format', 1, 1)
    if 'runs' in state:             # the recognizer's committed runs (core/ledger.py)
        from .ledger import RunLedger
        try:
            RunLedger.from_state(state['runs'])
        except ValueError as exc:
            raise KnowledgeFileError(f'experience.{exc}'[:500]) from None
    _int(state['episodes'], 'experience.episodes', 0)
    n_classes = _check_art(state['art'])
    _check_plans(state['plans'], n_classes)
    _check_knowledge(state['knowledge'], n_classes)
    solved = sum(len(v) for v in state['knowledge']['lengths'].values())
    if solved > state['episodes']:
        raise KnowledgeFileError(f"experience.episodes is {state['episodes']} but the knowledge "
                                 f'history records {solved} solved episodes')


# ---------------------------------------------------------------------------
# bytes <-> state


def encode_state(state: dict) -> bytes:
    """Return the knowledge file's bytes for an experience state."""
    body = _encode(state, 'experience')
    digest = hashlib.sha256(_canonical(body)).hexdigest()
    doc = {'format': FORMAT_NAME, 'version': FORMAT_VERSION, 'sha256': digest, 'experience': body}
    return (json.dumps(doc, indent=1, sort_keys=True, allow_nan=False) + '\n').encode('utf-8')


def decode_state(data: bytes, source: str = '<bytes>') -> dict:
    """Parse and validate knowledge-file bytes into an experience state dict."""
    return decode_state_digest(data, source)[0]


def decode_state_digest(data: bytes, source: str = '<bytes>') -> tuple[dict, str]:
    """decode_state's state and the file's sha256 (what a journal names as its base)."""
    try:
        return _decode_state(data)
    except KnowledgeFileError as exc:
        raise KnowledgeFileError(f'{source}: {exc}') from None
    except RecursionError:
        raise KnowledgeFileError(f'{source}: nested too deeply') from None


def _decode_state(data: bytes) -> tuple[dict, str]:
    if not isinstance(data, (bytes, bytearray)):
        raise KnowledgeFileError('expected bytes')
    if not data.strip():
        raise KnowledgeFileError('file is empty')
    try:
        text = bytes(data).decode('utf-8')
    except UnicodeDecodeError as exc:
        raise KnowledgeFileError(
            f'not UTF-8 text (byte {exc.start}): not a knowledge file') from None
    try:
        doc = json.loads(text, object_pairs_hook=_no_duplicates, parse_constant=_no_constant)
    except json.JSONDecodeError as exc:
        raise KnowledgeFileError(f'not valid JSON (truncated or altered?): {exc.msg} at line '
                                 f'{exc.lineno} column {exc.colno}') from None
    if not isinstance(doc, dict) or doc.get('format') != FORMAT_NAME:
        raise KnowledgeFileError(f'not a knowledge file (expected "format": "{FORMAT_NAME}")')
    version = doc.get('version')
    if type(version) is not int:
        raise KnowledgeFileError(f'format version must be an integer, got {version!r}'[:300])
    if version != FORMAT_VERSION:
        raise KnowledgeFileError(f'format version {version} is not supported (this build reads '
                                 f'version {FORMAT_VERSION})')
    _keys(doc, {'format', 'version', 'sha256', 'experience'}, 'file')
    body = doc['experience']
    digest = hashlib.sha256(_canonical(body)).hexdigest()
    if doc['sha256'] != digest:
        raise KnowledgeFileError('checksum mismatch: the experience was altered or damaged '
                                 f"(sha256 {str(doc['sha256'])[:64]!r} recorded, {digest} "
                                 f'computed)')
    state = _decode(body, 'experience')
    check_state(state)
    return state, digest


# ---------------------------------------------------------------------------
# files


def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY | getattr(os, 'O_DIRECTORY', 0))
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _temp_name(path: Path) -> Path:
    return path.with_name(f'.{path.name}.{os.getpid()}.tmp')


def _remove_stale_temps(path: Path) -> None:
    """Delete temp files of earlier saves whose process is gone (a crash mid-save leaves one)."""
    pattern = re.compile(rf'^\.{re.escape(path.name)}\.(\d+)\.tmp$')
    try:
        names = os.listdir(path.parent)
    except OSError:
        return
    for name in names:
        m = pattern.match(name)
        if not m:
            continue
        pid = int(m.group(1))
        if pid != os.getpid():
            try:
                os.kill(pid, 0)
                continue          # still alive: maybe saving right now
            except ProcessLookupError:
                pass
            except PermissionError:
                continue
        try:
            os.unlink(path.parent / name)
        except OSError:
            pass


def write_atomic(path: str | Path, data: bytes) -> None:
    """Replace `path` with `data` atomically: temp file, flush, fsync, os.replace, fsync dir."""
    path = Path(path)
    directory = path.parent if str(path.parent) else Path('.')
    _remove_stale_temps(path)
    tmp = _temp_name(path)
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        try:
            view = memoryview(data)
            while view:
                n = os.write(fd, view)
                view = view[n:]
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    _fsync_dir(directory)


def save_state(path: str | Path, state: dict) -> tuple[str, int]:
    """
    Validate `state` and write it to `path` atomically (the old file survives any failure).

    Then remove the file's journal (core/journal.py): its records are in the file now
    (a crash before the removal leaves a journal of an earlier save, which a load ignores).
    Returns the file's sha256 and size.
    """
    data = encode_state(state)
    doc = json.loads(data)
    check_state(_decode(doc['experience'], 'experience'))
    try:
        write_atomic(path, data)
    except OSError as exc:
        raise KnowledgeFileError(f'{path}: cannot save knowledge ({exc.strerror or exc}); '
                                 'the previous file is unchanged') from exc
    try:
        os.unlink(journal_path(path))
    except OSError:
        pass                        # none, or not removable: it names an earlier save
    return doc['sha256'], len(data)


def journal_path(path: str | Path) -> Path:
    """Return `<file>.journal`: the records of the commits since the file's last full save."""
    path = Path(path)
    return path.with_name(path.name + '.journal')


def copy_knowledge(src: str | Path, dst: str | Path) -> None:
    """Copy a knowledge file with what its journal adds (byte for byte when it has none)."""
    import shutil
    if journal_path(src).exists():
        save_state(dst, load_state(src))
        return
    shutil.copyfile(src, dst)
    try:
        os.unlink(journal_path(dst))
    except OSError:
        pass


def load_state(path: str | Path, warn=None) -> dict:
    """
    Read, parse and validate a knowledge file into an experience state dict.

    Its journal's records (`<file>.journal`, core/journal.py) are applied on top;
    `warn(text)` (default: logging) is told of a torn last record or a journal
    that belongs to another save of the file, both ignored.
    """
    return load_state_journal(path, warn)[0]


def load_state_journal(path: str | Path, warn=None):
    """load_state's state, the file's sha256 and the journal read (None: there was none)."""
    from .journal import replay
    data = read_input_file(path, 'knowledge file', KnowledgeFileError, MAX_FILE_BYTES)
    state, digest = decode_state_digest(data, str(Path(path)))
    state, journal = replay(path, state, digest, warn)
    return state, digest, journal


def save_knowledge(path: str | Path, experience) -> None:
    """Save an `Experience` to the knowledge file at `path` (atomic)."""
    save_state(path, experience.to_state())


def load_knowledge(path: str | Path, warn=None):
    """Load the Experience saved at `path` (with its journal); KnowledgeFileError says why not."""
    return experience_from_state(load_state(path, warn), path)


def experience_from_state(state: dict, path: str | Path):
    """Return the `Experience` of a loaded state; KnowledgeFileError names any problem."""
    from .experience import Experience
    try:
        return Experience.from_state(state)
    except (ValueError, TypeError, KeyError, IndexError) as exc:
        raise KnowledgeFileError(
            f'{path}: invalid experience ({type(exc).__name__}: {exc})'[:500]) from None


def load_knowledge_or_new(path: str | Path | None, factory):
    """
    (experience, loaded): the saved experience, or `factory()` when `path` is empty or absent.

    A file that exists but is refused raises KnowledgeFileError (never overwritten).
    """
    if path and Path(path).exists():
        return load_knowledge(path), True
    return factory(), False


# ---------------------------------------------------------------------------
# one writer at a time: an advisory lock on <file>.lock


def lock_path(path: str | Path) -> Path:
    path = Path(path)
    return path.with_name(path.name + '.lock')


def _me() -> str:
    """Return `process PID on HOST (what)`: the program (`-m` module, sub-command), namespace."""
    try:
        with open('/proc/self/cmdline', 'rb') as fh:
            argv = [a.decode(errors='replace') for a in fh.read().split(b'\0') if a]
    except OSError:
        argv = []
    what = ''
    if '-m' in argv[:-1]:
        i = argv.index('-m') + 1
        words = [argv[i]]
        words += [a for a in argv[i + 1:i + 2] if not a.startswith('-')]
        what = ' '.join(words)
    elif argv:
        what = Path(argv[0]).name
    ns = [a.split(':=', 1)[1] for a in argv if a.startswith('__ns:=')]
    if ns:
        what += f' in namespace {ns[0]}'
    return f'process {os.getpid()} on {os.uname().nodename}' + (f' ({what})' if what else '')


class KnowledgeLock:
    """
    An exclusive advisory lock (fcntl.flock) on `<file>.lock` while a run uses the knowledge file.

    The lock file holds a line naming its holder, so a refused run can say who
    has the file. flock locks die with their process, so a killed run never
    leaves a stale lock (the file itself stays; it is empty of meaning then).
    A lock file that cannot be created (a read-only directory: nobody can write
    the knowledge there either) is no lock and no error.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.fd: int | None = None

    def acquire(self) -> 'KnowledgeLock':
        import fcntl
        lp = lock_path(self.path)
        try:
            fd = os.open(lp, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError:
            try:
                fd = os.open(lp, os.O_RDONLY)
            except OSError:
                return self
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder_name(fd)
            os.close(fd)
            raise KnowledgeInUse(f'{self.path}: the knowledge file is in use by {holder}; '
                                 'one run at a time may write it (wait for that run, or use '
                                 'another file)')\
                from None
        try:
            name = (_me() + '\n').encode()
            os.pwrite(fd, name, 0)    # written before the truncation: never empty while held
            os.ftruncate(fd, len(name))
        except OSError:
            pass                      # a full disk: the lock holds, the holder stays unnamed
        self.fd = fd
        return self

    def release(self) -> None:
        if self.fd is not None:
            os.close(self.fd)         # closing drops the flock
            self.fd = None

    def __enter__(self) -> 'KnowledgeLock':
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


def _holder_name(fd: int, tries: int = 50) -> str:
    """Read the lock holder's name; it may not be written yet when the holder has just locked."""
    for _ in range(tries):
        holder = os.pread(fd, 4096, 0).decode('utf-8', errors='replace').strip()
        if holder:
            return holder
        time.sleep(0.01)
    return 'another process'


def check_not_locked(path: str | Path) -> None:
    """Raise KnowledgeInUse if another process holds the file's lock (takes and drops it)."""
    KnowledgeLock(path).acquire().release()


def save_with_fallback(path: str | Path, experience, fallback: str | Path | None,
                       save=None) -> str | None:
    """
    Save to `path`, or to `fallback` with the reason returned.

    None when saved. Else save to `fallback` and return the one-line reason:
    `FILE: OS ERROR; kept in FALLBACK` (or that the fallback could not be written either).
    `save()` (default: save_knowledge(path, experience)) is the save to `path`.
    """
    try:
        if save is None:
            save_knowledge(path, experience)
        else:
            save()
        return None
    except KnowledgeFileError as exc:
        cause = exc.__cause__
        why = (cause.strerror or str(cause)) if isinstance(cause, OSError) else str(exc)
    text = f'{path}: {why}'
    if not fallback:
        return text + '; no fallback file was given'
    try:
        save_knowledge(fallback, experience)
    except KnowledgeFileError as exc:
        cause = exc.__cause__
        fwhy = (cause.strerror or str(cause)) if isinstance(cause, OSError) else str(exc)
        return text + f'; the fallback {fallback} could not be written either: {fwhy}'
    return text + f'; kept in {fallback}'


# ---------------------------------------------------------------------------
# comparing states (tests, the kill loop)


def first_difference(a: Any, b: Any, where: str = 'state', extra_ok: bool = False) -> str | None:
    """
    Return where two states differ, None if they are equal (arrays: same dtype, shape, bytes).

    extra_ok: mappings of `b` may have keys `a` lacks (a newer writer's defaults).
    """
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        if not (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)):
            return f'{where}: array vs {type(b if isinstance(a, np.ndarray) else a).__name__}'
        if a.dtype != b.dtype or a.shape != b.shape:
            return f'{where}: {a.dtype}{a.shape} vs {b.dtype}{b.shape}'
        if a.tobytes() != b.tobytes():
            return f'{where}: array values differ'
        return None
    if isinstance(a, dict) and isinstance(b, dict):
        if (not set(a) <= set(b)) if extra_ok else set(a) != set(b):
            keys = (set(a) - set(b)) if extra_ok else set(a) ^ set(b)
            return f'{where}: keys {sorted(keys)} differ'
        for k in a:
            d = first_difference(a[k], b[k], f'{where}.{k}', extra_ok)
            if d:
                return d
        return None
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        if len(a) != len(b):
            return f'{where}: length {len(a)} vs {len(b)}'
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, f'{where}[{i}]', extra_ok)
            if d:
                return d
        return None
    if type(a) is not type(b) and not (isinstance(a, (int, float)) and isinstance(b, (int, float))
                                       and not isinstance(a, bool) and not isinstance(b, bool)):
        return f'{where}: {type(a).__name__} vs {type(b).__name__}'
    if a != b:
        return f'{where}: {a!r} vs {b!r}'[:300]
    return None


def normalize_state(state: Any, where: str = 'experience') -> Any:
    """`state` as a load would return it (tuples -> lists, numpy scalars -> Python numbers)."""
    return _decode(json.loads(json.dumps(_encode(state, where))), where)


def states_equal(a: Any, b: Any) -> bool:
    return first_difference(a, b) is None
