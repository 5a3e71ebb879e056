# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
The knowledge journal: one small record per commit beside the knowledge file.

Not a paper concept: how the recognizer keeps its knowledge file current after
every commit without rewriting the whole file (docs/knowledge-file.md, "The
journal"). `<file>.journal` is a JSON-lines file: a header naming the save it
extends (the file's sha256), then one record per commit, each the difference
(`diff`) between the state of the record before and the new one, with its own
sha256. A load (`persistence.load_state`) applies the records to the file's
state in order. A torn last record (a write cut short) is ignored with a
warning, the ones before it are kept; damage anywhere else refuses the journal
(`KnowledgeFileError`) rather than guess. A full save of the file removes the
journal (its records are in the file then).

`KnowledgeStore` is the writer: `commit` appends a record, written and
fdatasync'ed before it returns, and makes a full save instead when the journal
has grown to COMPACT_RATIO times the file.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
from pathlib import Path
from typing import Any, Callable

import numpy as np

from . import persistence as kp
from .persistence import journal_path, KnowledgeFileError

JOURNAL_FORMAT = 'artplan-knowledge-journal'
JOURNAL_VERSION = 1
#: a full save replaces the journal once the journal is this many times the file's size, so a
#: load reads at most about 5x the file (docs/knowledge-file.md, "The journal")
COMPACT_RATIO = 4.0

_log = logging.getLogger(__name__)


# ---------------------------------------------------------------------------
# differences between two states (decoded values or to_state() output)


def _plain(v: Any) -> Any:
    """Scalars as a load gives them back (numpy -> Python); other values unchanged."""
    if isinstance(v, np.generic) and not isinstance(v, np.ndarray):
        return v.item()
    return v


def _rows(a: np.ndarray) -> np.ndarray:
    """Return the rows of `a` as bytes (a row's bytes compare exactly, -0.0 with 0.0 too)."""
    width = a.itemsize * int(np.prod(a.shape[1:], dtype=np.int64))
    return np.ascontiguousarray(a).view(np.uint8).reshape(a.shape[0], width)


def _diff_array(old: Any, new: np.ndarray, where: str) -> dict | None:
    new = np.asarray(new)
    if (not isinstance(old, np.ndarray) or old.dtype != new.dtype or old.ndim != new.ndim
            or new.ndim == 0 or old.shape[1:] != new.shape[1:]):
        return {'=': kp._encode(new, where)}
    common = min(old.shape[0], new.shape[0])
    if old.shape == new.shape and old.tobytes() == new.tobytes():
        return None
    if new.itemsize * int(np.prod(new.shape[1:], dtype=np.int64)) == 0:
        changed = np.zeros(0, dtype=np.int64)
    else:
        changed = np.flatnonzero(np.any(_rows(old[:common]) != _rows(new[:common]), axis=1))
    at = np.concatenate([changed, np.arange(common, new.shape[0])]).astype(np.int64)
    if at.size == 0 and old.shape[0] == new.shape[0]:
        return None
    if at.size * 2 > new.shape[0] + 1:
        return {'=': kp._encode(new, where)}
    return {'rows': int(new.shape[0]), 'at': [int(i) for i in at],
            'data': kp._encode(new[at], where)}


def diff(old: Any, new: Any, where: str = 'experience') -> dict | None:
    """
    Return the patch that turns `old` into `new`, None when they are equal.

    `new` may be to_state() output (tuples, numpy scalars): compared as a load
    would give it back. Patches: {'=': value}, {'{}': {key: patch}, '-': [keys]},
    {'n': length, '@': [[index, patch], ...]} for lists,
    {'rows': n, 'at': [rows], 'data': array} for arrays whose rows changed, and
    {'str': [start, end, middle]} for a long text: old[:start] + middle + old[-end:].
    """
    if isinstance(new, np.ndarray):
        return _diff_array(old, new, where)
    if isinstance(new, dict):
        if not isinstance(old, dict):
            return {'=': kp._encode(new, where)}
        sub = {}
        for k, v in new.items():
            if k not in old:
                sub[k] = {'=': kp._encode(v, f'{where}.{k}')}
            else:
                p = diff(old[k], v, f'{where}.{k}')
                if p is not None:
                    sub[k] = p
        gone = [k for k in old if k not in new]
        if not sub and not gone:
            return None
        out: dict = {'{}': sub}
        if gone:
            out['-'] = gone
        return out
    if isinstance(new, (list, tuple)):
        if not isinstance(old, list):
            return {'=': kp._encode(new, where)}
        at = []
        # elements equal by Python's == and of one type are equal (the fast part: a commit
        # appends to long lists); the others are compared as above
        for i in [i for i, (a, b) in enumerate(zip(old, new))
                  if type(a) is not type(b) or a != b]:
            p = diff(old[i], new[i], f'{where}[{i}]')
            if p is not None:
                at.append([i, p])
        for i in range(len(old), len(new)):
            at.append([i, {'=': kp._encode(new[i], f'{where}[{i}]')}])
        if not at and len(old) == len(new):
            return None
        if len(at) * 2 > len(new) + 1:
            return {'=': kp._encode(new, where)}
        return {'n': len(new), '@': at}
    new = _plain(new)
    if type(old) is type(new) and old == new:
        return None
    if isinstance(new, str) and isinstance(old, str) and len(new) >= _LONG_TEXT:
        # a long text that changed in one place (the planner's random state: its index)
        p = _common(old, new, 1)
        s = _common(old[p:], new[p:], -1)
        if p + s >= len(new) // 2:
            return {'str': [p, s, new[p:len(new) - s]]}
    return {'=': kp._encode(new, where)}


#: texts at least this long are patched by what changed between a common start and end
_LONG_TEXT = 256


def _common(a: str, b: str, sign: int) -> int:
    """Return the length of the common start (sign 1) or end (sign -1) of a and b."""
    lo, hi = 0, min(len(a), len(b))
    while lo < hi:                    # bisection over slice compares (each done in C)
        mid = (lo + hi + 1) // 2
        same = a[:mid] == b[:mid] if sign > 0 else a[len(a) - mid:] == b[len(b) - mid:]
        if same:
            lo = mid
        else:
            hi = mid - 1
    return lo


def _bad(where: str, what: str) -> KnowledgeFileError:
    return KnowledgeFileError(f'{where}: {what}'[:500])


def apply(old: Any, patch: Any, where: str = 'experience') -> Any:
    """Return `old` with the JSON-decoded `patch` applied (new objects where it changes)."""
    if not isinstance(patch, dict):
        raise _bad(where, 'a patch must be a mapping')
    if set(patch) == {'='}:
        return kp._decode(patch['='], where)
    if '{}' in patch and set(patch) <= {'{}', '-'}:
        if not isinstance(old, dict) or not isinstance(patch['{}'], dict):
            raise _bad(where, 'a mapping patch for a value that is not a mapping')
        out = dict(old)
        for k in patch.get('-', []):
            if k not in out:
                raise _bad(where, f'the patch removes the absent key {k!r}')
            del out[k]
        for k, p in patch['{}'].items():
            if k == '__ndarray__':
                raise _bad(where, "the key '__ndarray__' is reserved")
            out[k] = apply(out.get(k), p, f'{where}.{k}') if k in out or set(p) == {'='} \
                else _missing(where, k)
        return out
    if set(patch) == {'n', '@'}:
        n, at = patch['n'], patch['@']
        if not isinstance(old, list) or type(n) is not int or not isinstance(at, list) \
                or not 0 <= n <= kp._MAX_DIM:
            raise _bad(where, 'a list patch for a value that is not a list')
        out = list(old[:n]) + [None] * max(0, n - len(old))
        filled = set(range(min(n, len(old))))
        for item in at:
            if not (isinstance(item, list) and len(item) == 2 and type(item[0]) is int
                    and 0 <= item[0] < n):
                raise _bad(where, f'bad list patch entry {item!r}'[:200])
            i, p = item
            out[i] = apply(out[i], p, f'{where}[{i}]') if i in filled else kp._decode(
                _whole(p, f'{where}[{i}]'), f'{where}[{i}]')
            filled.add(i)
        if len(filled) != n:
            raise _bad(where, f'the patch leaves list elements of {n} unset')
        return out
    if set(patch) == {'rows', 'at', 'data'}:
        return _apply_rows(old, patch, where)
    if set(patch) == {'str'}:
        spec = patch['str']
        if not (isinstance(old, str) and isinstance(spec, list) and len(spec) == 3
                and type(spec[0]) is int and type(spec[1]) is int and isinstance(spec[2], str)
                and spec[0] >= 0 and spec[1] >= 0 and spec[0] + spec[1] <= len(old)):
            raise _bad(where, 'a text patch that does not fit the text')
        p, n, middle = spec
        return old[:p] + middle + old[len(old) - n:]
    raise _bad(where, f'unknown patch keys {sorted(patch)!r}'[:200])


def _missing(where: str, key: str):
    raise _bad(where, f'the patch changes the absent key {key!r}')


def _whole(p: Any, where: str) -> Any:
    if not isinstance(p, dict) or set(p) != {'='}:
        raise _bad(where, 'a new list element must be a whole value')
    return p['=']


def _apply_rows(old: Any, patch: dict, where: str) -> np.ndarray:
    n, at = patch['rows'], patch['at']
    data = kp._decode_array(patch['data'], where) if isinstance(patch['data'], dict) else None
    if not isinstance(old, np.ndarray) or old.ndim == 0 or data is None:
        raise _bad(where, 'a row patch for a value that is not an array')
    if type(n) is not int or not 0 <= n <= kp._MAX_DIM or not isinstance(at, list) \
            or not all(type(i) is int and 0 <= i < n for i in at) or len(set(at)) != len(at):
        raise _bad(where, 'a row patch needs a row count and distinct rows below it')
    if data.dtype != old.dtype or data.shape != (len(at),) + old.shape[1:]:
        raise _bad(where, f'row patch data {data.dtype}{data.shape} do not fit the array '
                          f'{old.dtype}{old.shape}')
    if set(range(old.shape[0], n)) - set(at):
        raise _bad(where, 'a row patch leaves new rows unset')
    out = np.empty((n,) + old.shape[1:], dtype=old.dtype)
    keep = min(n, old.shape[0])
    out[:keep] = old[:keep]
    if at:
        out[np.asarray(at, dtype=np.int64)] = data
    return out


# ---------------------------------------------------------------------------
# the journal file


def _header(base: str) -> bytes:
    return (json.dumps({'format': JOURNAL_FORMAT, 'version': JOURNAL_VERSION, 'base': base},
                       sort_keys=True) + '\n').encode('ascii')


def encode_record(seq: int, patch: dict) -> bytes:
    """One journal line: the record number, the patch's sha256 and the patch (canonical)."""
    body = kp._canonical(patch)
    digest = hashlib.sha256(body).hexdigest()
    return b'{"seq":%d,"sha256":"%s","patch":%s}\n' % (seq, digest.encode('ascii'), body)


def _parse_record(line: bytes, seq: int) -> dict:
    """Return the patch of one journal line; KnowledgeFileError says what is wrong with it."""
    try:
        rec = json.loads(line.decode('utf-8'), object_pairs_hook=kp._no_duplicates,
                         parse_constant=kp._no_constant)
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise KnowledgeFileError(f'not a JSON record ({exc})'[:300]) from None
    if not isinstance(rec, dict) or set(rec) != {'seq', 'sha256', 'patch'}:
        raise KnowledgeFileError('a record needs exactly the keys seq, sha256, patch')
    if rec['seq'] != seq:
        raise KnowledgeFileError(f"record number {rec['seq']!r}, expected {seq}"[:300])
    if hashlib.sha256(kp._canonical(rec['patch'])).hexdigest() != rec['sha256']:
        raise KnowledgeFileError('checksum mismatch (altered or damaged)')
    return rec['patch']


class Journal:
    """What `read_journal` found: the base it extends, its patches, and what was wrong."""

    def __init__(self, path: Path, base: str | None, patches: list, torn: str | None,
                 size: int) -> None:
        self.path, self.base, self.patches, self.torn, self.size = (
            path, base, patches, torn, size)
        self.stale = False            # replay: it extends another save than the file's


def read_journal(path: str | Path) -> Journal | None:
    """
    Read `<path>.journal`; None when there is none.

    A last line that is incomplete or damaged is `torn` (a write cut short:
    it was never acknowledged); damage before the last line is a
    KnowledgeFileError naming the journal and the record.
    """
    jp = journal_path(path)
    try:
        with open(jp, 'rb') as fh:
            data = fh.read(kp.MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise KnowledgeFileError(f'{jp}: cannot read the journal ({exc.strerror or exc})') \
            from None
    if len(data) > kp.MAX_FILE_BYTES:
        raise KnowledgeFileError(f'{jp}: the journal is larger than {kp.MAX_FILE_BYTES} bytes')
    lines = data.split(b'\n')
    tail = lines.pop()          # b'' when the file ends with a newline
    if not lines:               # not even a whole header: a journal being created
        return Journal(jp, None, [], 'an incomplete header' if tail else None, len(data))
    try:
        head = json.loads(lines[0].decode('utf-8'))
        ok = (isinstance(head, dict) and head.get('format') == JOURNAL_FORMAT
              and isinstance(head.get('base'), str))
    except (UnicodeDecodeError, json.JSONDecodeError):
        ok = False
    if not ok:
        raise KnowledgeFileError(f'{jp}: not a knowledge journal (bad header line)')
    if head.get('version') != JOURNAL_VERSION:
        raise KnowledgeFileError(f"{jp}: journal version {head.get('version')!r} is not "
                                 f'supported (this build reads version {JOURNAL_VERSION})'[:300])
    patches, torn = [], None
    for i, line in enumerate(lines[1:], start=1):
        try:
            patches.append(_parse_record(line, i))
        except KnowledgeFileError as exc:
            if i == len(lines) - 1 and not tail:
                torn = f'record {i} is damaged ({exc})'
                break
            total = len(lines) - 1 + bool(tail)
            raise KnowledgeFileError(f'{jp}: record {i} (line {i + 1}) of {total}: {exc}; the '
                                     'records after it cannot be applied: move the journal away '
                                     'to load the file as of its last full save') from None
    if tail and torn is None:
        torn = f'record {len(lines)} is incomplete ({len(tail)} bytes, no line end)'
    return Journal(jp, head['base'], patches, torn, len(data))


def replay(path: str | Path, state: dict, digest: str, warn: Callable[[str], None] | None = None
           ) -> tuple[dict, Journal | None]:
    """
    Apply the journal of the knowledge file `path` (whose state and sha256 are given).

    Returns the state with every whole record applied (validated as a load
    validates) and the journal read (None: there is none). A torn last record
    and a journal that extends another save than the file's are ignored and told
    to `warn`; anything else wrong is a KnowledgeFileError.
    """
    warn = warn or _log.warning
    journal = read_journal(path)
    if journal is None:
        return state, None
    if journal.base is not None and journal.base != digest:
        if journal.patches or journal.torn:
            warn(f'{journal.path}: ignored: its {len(journal.patches)} record(s) extend another '
                 f'save of {Path(path).name} than the one there now (a full save after them, '
                 'which holds them, or a file replaced by hand)')
        journal.stale = True
        return state, journal
    journal.stale = False
    for i, patch in enumerate(journal.patches, start=1):
        state = apply(state, patch, f'{journal.path}: record {i}: experience')
    if journal.patches:
        try:
            kp.check_state(state)
        except KnowledgeFileError as exc:
            raise KnowledgeFileError(f'{journal.path}: the state after its '
                                     f'{len(journal.patches)} record(s) is refused: {exc}'[:500]) \
                from None
    if journal.torn:
        warn(f'{journal.path}: its last record was cut short and is ignored ({journal.torn}): '
             f'a commit that was never acknowledged; the {len(journal.patches)} record(s) before '
             'it are kept')
    return state, journal


# ---------------------------------------------------------------------------
# the writer


class KnowledgeStore:
    """
    The knowledge file of one writer, kept current by its journal.

    `load` reads the file and its journal (and makes a full save when the
    journal had records, so the next records start from a clean one); `commit`
    appends the difference from the last record or save, written and
    fdatasync'ed before it returns; `save` writes the whole file and removes
    the journal. Failures raise KnowledgeFileError (cause: the
    OSError), after which the next `commit` makes a full save.
    """

    def __init__(self, path: str | Path, warn: Callable[[str], None] | None = None) -> None:
        self.path = Path(path)
        self.jpath = journal_path(path)
        self.warn = warn or _log.warning
        self.base: dict | None = None     # the state the file and journal hold now
        self.digest: str | None = None    # sha256 of the file's save (None: a full save is due)
        self.file_bytes = 0
        self.journal_bytes = 0
        self.good_bytes = 0               # the journal's length before the record being written
        self.seq = 0
        self.fd: int | None = None

    # --- reading -------------------------------------------------------------
    def load(self, factory):
        """(experience, loaded): the file with its journal applied, or factory() if absent."""
        if not self.path.exists():
            self._set_aside_orphan()
            return factory(), False
        state, digest, journal = kp.load_state_journal(self.path, self.warn)
        experience = kp.experience_from_state(state, self.path)
        self.base, self.digest = state, digest
        self.file_bytes = self.path.stat().st_size
        if journal is not None and (journal.patches or journal.torn or journal.stale):
            if journal.stale and journal.patches:
                self._set_aside(journal.path, 'extends another save')
            try:
                self.save(experience)     # the journal's records into the file; a clean one next
            except KnowledgeFileError as exc:     # e.g. a read-only file system: the journal
                self.warn(f'{exc}; the journal {self.jpath} stays as it is')    # is kept, and
                self.digest = None        # the first commit tries the whole file (then fallback)
        return experience, True

    def _set_aside_orphan(self) -> None:
        """Keep a journal without its file (the file moved away) aside, unless it holds nothing."""
        try:
            journal = read_journal(self.path)
        except KnowledgeFileError:
            journal = None
        else:
            if journal is None:
                return
            if not journal.patches:
                try:
                    os.unlink(self.jpath)
                except OSError:
                    pass
                return
        self._set_aside(self.jpath, f'has no knowledge file {self.path.name} beside it')

    def _set_aside(self, jp: Path, why: str) -> None:
        """Keep a journal that does not belong to the file under another name (never lost)."""
        import time
        aside = jp.with_name(f'{jp.name}.{time.strftime("%Y%m%dT%H%M%S")}.{os.getpid()}.stale')
        try:
            os.replace(jp, aside)
        except OSError as exc:
            self.warn(f'{jp}: {why} and could not be kept aside ({exc.strerror or exc})')
            return
        self.warn(f'{jp} {why}: kept as {aside.name}, not applied')

    # --- writing -------------------------------------------------------------
    def save(self, experience, state: dict | None = None) -> None:
        """Write the whole file (atomic) and remove the journal."""
        state = experience.to_state() if state is None else state
        self._close_journal()
        self.digest = None
        self.digest, self.file_bytes = kp.save_state(self.path, state)
        self.base, self.seq, self.journal_bytes = state, 0, 0

    def commit(self, experience) -> None:
        """Make the file + journal hold `experience`: a record, or a full save when one is due."""
        state = experience.to_state()
        if (self.digest is None or self.base is None
                or self.journal_bytes > COMPACT_RATIO * self.file_bytes):
            self.save(experience, state)
            return
        patch = diff(self.base, state)
        if patch is None:
            return
        line = encode_record(self.seq + 1, patch)
        try:
            self._append(line)
        except OSError as exc:
            self._close_journal(truncate=True)
            self.digest = None        # the next commit saves the whole file
            raise KnowledgeFileError(f'{self.path}: cannot save knowledge '
                                     f'({exc.strerror or exc}); the previous file is unchanged') \
                from exc
        self.seq += 1
        self.base = state

    def _append(self, line: bytes) -> None:
        """Write one record and fdatasync it: on the disk before the commit is answered."""
        if self.fd is None:
            self._open_journal()
        self.good_bytes = self.journal_bytes
        _write_all(self.fd, line)
        self.journal_bytes += len(line)
        os.fdatasync(self.fd)

    def _open_journal(self) -> None:
        """Create the journal: its header, fsync'ed with its directory entry."""
        fd = os.open(self.jpath, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | os.O_APPEND, 0o644)
        try:
            head = _header(self.digest)
            _write_all(fd, head)
            os.fsync(fd)
            kp._fsync_dir(self.jpath.parent)
        except OSError:
            os.close(fd)
            try:
                os.unlink(self.jpath)
            except OSError:
                pass
            raise
        self.fd = fd
        self.journal_bytes = len(head)

    def _close_journal(self, truncate: bool = False) -> None:
        fd, self.fd = self.fd, None
        if fd is None:
            return
        if truncate:                  # a record cut short by the error: not left as a tail
            try:
                os.ftruncate(fd, self.good_bytes)
            except OSError:
                pass
        os.close(fd)

    def close(self) -> None:
        """Close the journal (every record is on the disk already)."""
        self._close_journal()

    @property
    def pending(self) -> int:
        """Return the records written to the journal since the last full save."""
        return self.seq


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        n = os.write(fd, view)
        view = view[n:]
