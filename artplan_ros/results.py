# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
results.json and knowledge.csv: writing, reading and the `summary` object.

results.json holds a top-level list `episodes` (EpisodeResult.to_dict, in the
order run) and a `summary` computed from those episodes only, so anyone can
recompute every summary number (and every number of report.md) from the list.
A run over several seeds (`--seeds`) has a summary of per-seed summaries
(`per_seed`) and their `mean` and `sd` (summarize_seeds).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
import statistics
from typing import Iterable, Sequence

PHASES = ('train-organized', 'train-random', 'test', 'run')
KNOWLEDGE_COLUMNS = ('phase', 'index', 'sample', 'scenario', 'paradigm', 'class_id',
                     'new_class', 'used_plan', 'reached_goal', 'knowledge_level', 'n_classes')
#: extra knowledge.csv columns, written when the episodes carry them (experiments)
KNOWLEDGE_EXTRA_COLUMNS = ('seed', 'test_set')
#: the k plateau: the first sample whose k is at least this share of the phase's maximum
PLATEAU_SHARE = 0.95


class ResultsError(ValueError):
    """A results.json that cannot be read back; the message names the file."""


def _as_dict(ep) -> dict:
    return ep if isinstance(ep, dict) else ep.to_dict()


def _jsonable(value):
    """Plain JSON values (numpy scalars -> Python; non-finite floats -> None)."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if hasattr(value, 'item') and not isinstance(value, (str, bytes)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _ratio(ep: dict) -> float | None:
    """path_length / shortest_path of a solved episode (None if undefined)."""
    if not ep.get('reached_goal') or not ep.get('shortest_path'):
        return None
    return ep['path_length'] / ep['shortest_path']


def _mean(values: Iterable[float | None]) -> float | None:
    vals = [v for v in values if v is not None]
    return float(sum(vals) / len(vals)) if vals else None


def phase_summary(episodes: Sequence[dict]) -> dict:
    """
    Numbers of one phase (one robot's run through one scenario list).

    new_classes counts episodes that created an output neuron; solved_from_experience
    counts episodes that followed a stored plan, never searched and reached the goal;
    k_max_sample is the 1-based sample number at which k first reached its maximum,
    k_plateau_sample the first at which k >= PLATEAU_SHARE * that maximum.
    """
    eps = list(episodes)
    if not eps:
        return {'episodes': 0}
    ks = [float(e['knowledge_level']) for e in eps]
    k_max = max(ks)
    first_max = ks.index(k_max)
    plateau = next((i for i, k in enumerate(ks) if k >= PLATEAU_SHARE * k_max), first_max)
    n_final = int(eps[-1]['n_classes'])
    n_start = n_final - sum(1 for e in eps if e['new_class'])
    first = [e for e in eps if e['new_class']]
    experienced = [e for e in eps if e['used_plan']]
    return {
        'episodes': len(eps),
        'reached_goal': sum(1 for e in eps if e['reached_goal']),
        'classes': n_final,
        'classes_at_start': n_start,
        'new_classes': len(first),
        'used_plan': len(experienced),
        'searched': sum(1 for e in eps if e['searched']),
        'solved_from_experience': sum(1 for e in eps if e['used_plan'] and not e['searched']
                                      and e['reached_goal']),
        'k_final': ks[-1],
        'k_max': k_max,
        'k_max_sample': first_max + 1,
        'k_plateau_sample': plateau + 1,
        'collisions': sum(int(e['collisions']) for e in eps),
        'mean_path_over_shortest': _mean(_ratio(e) for e in eps),
        'mean_path_over_shortest_first_encounter': _mean(_ratio(e) for e in first),
        'first_encounter_solved': sum(1 for e in first if _ratio(e) is not None),
        'mean_path_over_shortest_with_experience': _mean(_ratio(e) for e in experienced),
        'with_experience_solved': sum(1 for e in experienced if _ratio(e) is not None),
    }


def adjusted_rand_index(labels_a: Sequence, labels_b: Sequence) -> float:
    """
    Return the adjusted Rand index (Hubert & Arabie 1985) of two labelings of the same items.

    The pair-counting form sklearn.metrics.adjusted_rand_score uses (test/test_experiment.py
    checks the two equal); written here because importing scikit-learn cost every
    experiment about a second for these few lines.
    """
    import numpy as np

    _, ia = np.unique(np.asarray(labels_a), return_inverse=True)
    _, ib = np.unique(np.asarray(labels_b), return_inverse=True)
    n = int(len(ia))
    table = np.zeros((int(ia.max(initial=-1)) + 1, int(ib.max(initial=-1)) + 1), dtype=np.int64)
    np.add.at(table, (ia, ib), 1)
    squares = int((table ** 2).sum())
    fp = int(table.dot(table.sum(axis=0)).sum()) - squares     # pairs together in b only
    fn = int(table.T.dot(table.sum(axis=1)).sum()) - squares   # pairs together in a only
    tp = squares - n
    tn = n * n - fp - fn - squares
    if fn == 0 and fp == 0:
        return 1.0
    return 2.0 * (tp * tn - fn * fp) / ((tp + fn) * (fn + tn) + (tp + fp) * (fp + tn))


def partition_agreement(episodes: Sequence[dict], phase_a: str = 'train-organized',
                        phase_b: str = 'train-random') -> dict | None:
    """Adjust Rand index between the class labels two runs gave the same scenarios."""
    a = {e['scenario']: e['class_id'] for e in episodes if e['phase'] == phase_a}
    b = {e['scenario']: e['class_id'] for e in episodes if e['phase'] == phase_b}
    common = sorted(set(a) & set(b))
    if not common:
        return None
    ari = adjusted_rand_index([a[s] for s in common], [b[s] for s in common])
    return {'phases': [phase_a, phase_b], 'scenarios': len(common), 'adjusted_rand_index': ari,
            'identical': bool(ari == 1.0)}


def ordered_test_sets(episodes: Sequence[dict]) -> list[str]:
    """Return the test sets of the `test` episodes, in the order they ran."""
    return list(dict.fromkeys(e['test_set'] for e in episodes
                              if e['phase'] == 'test' and e.get('test_set') is not None))


def summarize(episodes: Sequence, **meta) -> dict:
    """
    Return the `summary` object: per-phase numbers, the partition agreement, and `meta`.

    With several test sets, `phases.test` is the first one's (the default random
    set, or the first --test FILE) and `test_sets` holds every set's numbers.
    """
    eps = [_as_dict(e) for e in episodes]
    phases = [p for p in PHASES if any(e['phase'] == p for e in eps)]
    phases += sorted({e['phase'] for e in eps} - set(phases))
    names = ordered_test_sets(eps)

    def of_phase(p: str) -> list[dict]:
        sel = [e for e in eps if e['phase'] == p]
        return [e for e in sel if e.get('test_set') == names[0]] if p == 'test' and names else sel

    out = dict(meta)
    out['episodes'] = len(eps)
    out['phases'] = {p: phase_summary(of_phase(p)) for p in phases}
    if names:
        out['test_sets'] = {n: phase_summary([e for e in eps if e['phase'] == 'test'
                                              and e.get('test_set') == n]) for n in names}
    agreement = partition_agreement(eps)
    if agreement is not None:
        out['partition_agreement'] = agreement
    first = [e for e in eps if e['new_class']]
    experienced = [e for e in eps if e['used_plan']]
    out['path_over_shortest'] = {
        'first_encounter': _mean(_ratio(e) for e in first),
        'first_encounter_solved': sum(1 for e in first if _ratio(e) is not None),
        'with_experience': _mean(_ratio(e) for e in experienced),
        'with_experience_solved': sum(1 for e in experienced if _ratio(e) is not None),
    }
    return _jsonable(out)


def _across(values: list, stat):
    """
    `stat` over one summary key's values across seeds (recursing into dicts).

    Numbers (booleans as 0/1) give stat(numbers), seeds without the key or with
    null are left out; any other value is kept if every seed has the same one,
    else null.
    """
    present = [v for v in values if v is not None]
    if not present:
        return None
    if all(isinstance(v, dict) for v in present):
        keys = list(dict.fromkeys(k for v in present for k in v))
        return {k: _across([v.get(k) for v in present], stat) for k in keys}
    if all(isinstance(v, (int, float)) for v in present):
        return stat([float(v) for v in present])
    return present[0] if all(v == present[0] for v in present) else None


def _mean_of(values: list[float]) -> float:
    return statistics.fmean(values)


def _sd_of(values: list[float]) -> float | None:
    """Sample standard deviation (n - 1); null for a single value."""
    return statistics.stdev(values) if len(values) >= 2 else None


def aggregate(summaries: Sequence[dict]) -> tuple[dict, dict]:
    """(mean, sd) of per-seed summaries: the same keys as one summary (see _across)."""
    per = [_jsonable(s) for s in summaries]
    return _across(per, _mean_of) or {}, _across(per, _sd_of) or {}


def summarize_seeds(per_seed: Sequence[dict], **meta) -> dict:
    """Return the summary of a run over several seeds: meta, `per_seed`, `mean` and `sd`."""
    mean, sd = aggregate(per_seed)
    out = dict(meta)
    out['seeds'] = [s.get('seed') for s in per_seed]
    out['episodes'] = sum(int(s.get('episodes', 0)) for s in per_seed)
    out['per_seed'] = list(per_seed)
    out['mean'] = mean
    out['sd'] = sd
    return _jsonable(out)


def _atomic_write(path: Path, text: str) -> None:
    """Write via a temporary file and rename (core.persistence): no half file after a crash."""
    from artplan_ros.core.persistence import write_atomic

    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, text.encode('utf-8'))


def write_results(path: str | Path, episodes: Sequence, summary: dict | None = None,
                  **meta) -> dict:
    """Write results.json ({"episodes": [...], "summary": {...}}); returns the document."""
    eps = [_jsonable(_as_dict(e)) for e in episodes]
    doc = {'episodes': eps, 'summary': summary if summary is not None else summarize(eps, **meta)}
    _atomic_write(Path(path), json.dumps(doc, indent=1, allow_nan=False) + '\n')
    return doc


def read_results(path: str | Path) -> dict:
    """Read results.json back; ResultsError names the file and the problem."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding='utf-8'))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ResultsError(f'{path}: cannot read results: {exc}') from exc
    if not isinstance(doc, dict) or not isinstance(doc.get('episodes'), list):
        raise ResultsError(f"{path}: expected a top-level list 'episodes'")
    return doc


def write_knowledge_csv(path: str | Path, episodes: Sequence) -> None:
    """knowledge.csv: k and N after every episode, one row per episode (Figures 6-8's data)."""
    import io
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    eps = [_as_dict(e) for e in episodes]
    columns = KNOWLEDGE_COLUMNS + tuple(c for c in KNOWLEDGE_EXTRA_COLUMNS
                                        if any(c in e for e in eps))
    w.writerow(columns)
    for e in eps:
        row = dict(e, sample=int(e['index']) + 1)
        w.writerow([(repr(float(row[c])) if c == 'knowledge_level' else
                     int(row[c]) if isinstance(row[c], bool) else
                     '' if row.get(c) is None else row[c])
                    for c in columns])
    _atomic_write(Path(path), buf.getvalue())


def read_knowledge_csv(path: str | Path) -> list[dict]:
    """knowledge.csv rows with numbers parsed."""
    with open(path, newline='', encoding='utf-8') as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for c in ('index', 'sample', 'class_id', 'n_classes'):
            r[c] = int(r[c])
        if 'seed' in r:
            r['seed'] = int(r['seed'])
        if 'test_set' in r:
            r['test_set'] = r['test_set'] or None
        for c in ('new_class', 'used_plan', 'reached_goal'):
            r[c] = bool(int(r[c]))
        r['knowledge_level'] = float(r['knowledge_level'])
    return rows
