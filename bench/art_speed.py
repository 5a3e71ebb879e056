# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
ART throughput: our ShadowedART and FuzzyART vs every FuzzyART backend of artlib, one run.

Inputs (seeded): the 134 training grids of 20x20 (core.generator) and 2,000
random 64x64 grids of rectangles; rho in {0.5, 0.7, 0.9}, beta in {1.0, 0.1}.
A contender's time is one whole fit over the grids in the given order (best
of several runs, and the median; every contender has the same number of runs, in
one carry-over balanced interleaving, see balanced_order). Fuzzy ART
contenders all fit the same complement-coded array (artlib's preparation with
the data bounds fixed at 0 and 1, which is ``FuzzyART.prepare_data``); the
shadowed ART fits the raw binary grids, so its shadow transform and CCS
initiation are inside its time. Beside each fit, two per-sample rows: ``learn``
(one sample, working mode) and ``classify`` (one sample, no update), each
contender presenting every sample once, one call per sample, to its own model
fitted on the same set beforehand (not timed); artlib's are ``partial_fit`` and
``predict`` of one row. Our fuzzy ART's labels must equal artlib's in every
configuration for fit and learn (artlib's predict skips the vigilance test, so
classify labels are only counted). Run ``python -m bench.art_speed [--quick]``.
"""

from __future__ import annotations

import argparse
import random
import time
import warnings

from bench.common import md_table, report, verdict
import numpy as np

RHOS = (0.5, 0.7, 0.9)
BETAS = (1.0, 0.1)
ALPHA = 1e-3


def grids_20(seed: int | None = None) -> np.ndarray:
    """Return the 134 training grids (20x20) of the default set."""
    from artplan_ros.core.generator import generate_training_set
    sets = generate_training_set() if seed is None else generate_training_set(seed)
    return np.array([s.grid for s in sets], dtype=np.uint8)


def grids_random(count: int, size: int, seed: int = 64) -> np.ndarray:
    """`count` seeded size x size grids, each 2-6 rectangles (structure-view-like density)."""
    rng = random.Random(seed)
    out = np.zeros((count, size, size), dtype=np.uint8)
    s = size / 20.0
    for g in out:
        for _ in range(rng.randint(2, 6)):
            h, w = rng.randint(1, max(1, round(3 * s))), rng.randint(2, max(2, round(8 * s)))
            r, c = rng.randint(0, size - h), rng.randint(0, size - w)
            g[r:r + h, c:c + w] = 1
    return out


def artlib_backends() -> tuple[dict, list[str]]:
    """Every FuzzyART (clustering) backend artlib offers here: name -> factory(rho, beta)."""
    import artlib
    out, notes = {}, []
    out['artlib python (numba)'] = lambda rho, beta: artlib.FuzzyART(rho=rho, alpha=ALPHA,
                                                                     beta=beta)
    try:
        from artlib.optimized.backends.cpp.FuzzyART import FuzzyART as CppFuzzyART
        out['artlib c++'] = lambda rho, beta: CppFuzzyART(rho=rho, alpha=ALPHA, beta=beta)
    except ImportError as exc:  # pragma: no cover - depends on the wheel
        notes.append(f'artlib c++ backend unavailable: {exc}')
    try:
        import torch  # noqa: F401
        notes.append("torch is installed, but artlib's torch backend exists only for "
                     'FuzzyARTMAP (supervised), not for FuzzyART clustering')
    except ImportError:
        notes.append("artlib's torch backend: PyTorch is not installed (and artlib offers it "
                     'only for FuzzyARTMAP, supervised); not measured')
    return out, notes


def _artlib_fit(factory, rho, beta, Xp):
    def run():
        m = factory(rho, beta)
        m.set_data_bounds(np.zeros(Xp.shape[1] // 2), np.ones(Xp.shape[1] // 2))
        m.fit(Xp)
        return np.asarray(m.labels_, dtype=np.int64)
    return run


def _per_sample(make, call, samples):
    """
    Return a contender for one-sample calls.

    make() builds a fitted model (not timed), then
    call(model, sample) once per sample; returns (seconds, labels).
    """
    def run():
        model = make()
        t0 = time.perf_counter()
        out = [call(model, x) for x in samples]
        return time.perf_counter() - t0, np.asarray(out, dtype=np.int64)
    return run


def balanced_order(n: int, repeats: int) -> list[int]:
    """
    Return a run order of n contenders, each run at least `repeats` times, carry-over balanced.

    An Eulerian circuit of the complete directed graph on the n contenders (every ordered
    pair (a, b), a != b, once: b runs right after a exactly once), repeated: each contender
    runs n - 1 times per circuit and follows every other contender equally often (the
    circuit closes on itself, so the repeats keep the balance). A contender that starts cold
    after another library's run (caches and branch predictors filled by that run) is so
    treated exactly as every other one. A plain rotation of one order would let each
    contender follow mostly the same neighbour.
    """
    if n <= 1:
        return [0] * max(1, repeats)
    out_edges = {a: [b for b in range(n) if b != a] for a in range(n)}
    stack, circuit = [0], []
    while stack:                                  # Hierholzer: the circuit, deterministic
        v = stack[-1]
        if out_edges[v]:
            stack.append(out_edges[v].pop(0))
        else:
            circuit.append(stack.pop())
    circuit = circuit[::-1][:-1]                  # closed walk: its last vertex is its first
    laps = -(-repeats // (n - 1))
    return circuit * laps


def timed_balanced(contenders, repeats: int, self_timed: bool = False) -> dict:
    """
    Return name -> (best seconds, its output, every time) over balanced_order's runs.

    Every contender gets the same number of timed runs in the same carry-over balanced
    interleaving; no untimed warm-up run of its own. self_timed: a contender returns
    (seconds, output) itself (its setup excluded), else its whole call is timed.
    """
    items = list(contenders)
    times: dict = {name: [] for name, _ in items}
    best: dict = {}
    for k in balanced_order(len(items), repeats):
        name, fn = items[k]
        if self_timed:
            t, out = fn()
        else:
            t0 = time.perf_counter()
            out = fn()
            t = time.perf_counter() - t0
        times[name].append(t)
        if name not in best or t < best[name][0]:
            best[name] = (t, out)
    return {name: (best[name][0], best[name][1], times[name]) for name, _ in items}


def _ours(cls, rho, beta, data, **kw):
    def make():
        m = cls(rho=rho, beta=beta, **kw)
        m.fit(data)
        return m
    return make


def _artlib_model(factory, rho, beta, Xp):
    def make():
        m = factory(rho, beta)
        m.set_data_bounds(np.zeros(Xp.shape[1] // 2), np.ones(Xp.shape[1] // 2))
        m.fit(Xp)
        return m
    return make


def _artlib_learn(m, x):
    m.partial_fit(x[None])
    return int(m.labels_[-1])


def _artlib_classify(m, x):
    return int(np.asarray(m.predict(x[None]))[0])


def blas_info() -> str:
    try:
        from threadpoolctl import threadpool_info
        return '; '.join(f"{i.get('internal_api')} {i.get('version')} "
                         f"{i.get('architecture', '')} threads={i.get('num_threads')}"
                         for i in threadpool_info())
    except Exception as exc:  # noqa: BLE001
        return f'threadpoolctl unavailable ({exc})'


def run(quick: bool, repeats: int | None = None, write: bool = True) -> dict:
    from artplan_ros.core.art import FuzzyART, ShadowedART

    repeats = repeats or 2
    n64 = 300 if quick else 2000
    datasets = [('134 x 20x20', grids_20()), (f'{n64} x 64x64', grids_random(n64, 64))]
    backends, notes = artlib_backends()
    warnings.filterwarnings('ignore')
    # warm up every compiled kernel on a tiny input
    tiny = datasets[0][1][:4]
    tp = FuzzyART.prepare_data(tiny.reshape(4, -1))
    FuzzyART(rho=0.5, beta=1.0, alpha=ALPHA).fit(tp)
    ShadowedART(rho=0.5, beta=0.1).fit(tiny)
    for f in backends.values():
        _artlib_fit(f, 0.5, 1.0, tp)()

    rows, target_rows, results = [], [], {}
    all_equal = True
    runs_of: set = set()
    ops = ('fit', 'learn (one sample)', 'classify (one sample)')
    for dname, grids in datasets:
        P = grids.shape[0]
        Xp = FuzzyART.prepare_data(grids.reshape(P, -1))
        for rho in RHOS:
            for beta in BETAS:
                cont = [('ours fuzzy', lambda: FuzzyART(rho=rho, beta=beta, alpha=ALPHA).fit(Xp)),
                        ('ours shadowed', lambda: ShadowedART(rho=rho, beta=beta).fit(grids))]
                slow = []
                for name, f in backends.items():
                    if 'python' in name and quick and P > 200:
                        slow.append(name)          # too slow for the quick mode
                        continue
                    cont.append((name, _artlib_fit(f, rho, beta, Xp)))
                n_rep = 4 * repeats if P <= 200 else repeats
                fit_best = timed_balanced(cont, n_rep)
                per_op = {'fit': fit_best}
                for op, ours_call, art_call in (
                        ('learn (one sample)', lambda m, x: m.learn(x).class_id, _artlib_learn),
                        ('classify (one sample)', lambda m, x: m.classify(x).class_id,
                         _artlib_classify)):
                    c2 = [('ours fuzzy', _per_sample(_ours(FuzzyART, rho, beta, Xp, alpha=ALPHA),
                                                     ours_call, Xp)),
                          ('ours shadowed', _per_sample(_ours(ShadowedART, rho, beta, grids),
                                                        ours_call, grids))]
                    for name, f in backends.items():
                        if name not in slow:
                            c2.append((name, _per_sample(_artlib_model(f, rho, beta, Xp),
                                                         art_call, Xp)))
                    per_op[op] = timed_balanced(c2, n_rep, self_timed=True)
                for op in ops:
                    best = per_op[op]
                    rate = {k: P / v[0] for k, v in best.items()}
                    med = {k: P / float(np.median(v[2])) for k, v in best.items()}
                    runs_of.update(len(v[2]) for v in best.values())
                    lab = {k: np.asarray(v[1]) for k, v in best.items()}
                    ours = lab['ours fuzzy']
                    eq = {k: bool(np.array_equal(ours, lab[k])) for k in backends if k in lab}
                    if op.startswith('classify'):
                        # artlib's predict is the best T with no vigilance test; ours is the
                        # best T among resonating neurons (-1 if none): told apart, not judged
                        same = min(int((ours == lab[k]).sum()) for k in backends if k in lab)
                        agree = f"{same} of {P} same (artlib's predict has no vigilance test)"
                    else:
                        all_equal &= all(eq.values())
                        agree = 'yes' if all(eq.values()) else \
                            'NO: ' + ','.join(k for k, v in eq.items() if not v)
                    art_rates = {k: rate[k] for k in backends if k in rate}
                    fastest = max(art_rates, key=art_rates.get)
                    r_f = rate['ours fuzzy'] / art_rates[fastest]
                    r_s = rate['ours shadowed'] / art_rates[fastest]
                    art_med = {k: med[k] for k in backends if k in med}
                    fastest_med = max(art_med, key=art_med.get)
                    m_f = med['ours fuzzy'] / art_med[fastest_med]
                    m_s = med['ours shadowed'] / art_med[fastest_med]
                    results[(dname, rho, beta, op)] = {'rates': rate, 'equal': eq,
                                                       'fastest': fastest, 'fuzzy_ratio': r_f,
                                                       'shadow_ratio': r_s, 'medians': med,
                                                       'fuzzy_median_ratio': m_f,
                                                       'shadow_median_ratio': m_s}
                    rows.append([dname, rho, beta, op, f"{rate['ours fuzzy']:,.0f}",
                                 f"{rate['ours shadowed']:,.0f}"]
                                + [f'{rate[k]:,.0f}' if k in rate else 'skipped (quick)'
                                   for k in backends]
                                + [f'{r_f:.2f}x', f'{r_s:.2f}x', f'{m_f:.2f}x / {m_s:.2f}x',
                                   f'{int(ours.max()) + 1} / ' + '/'.join(
                                       str(int(lab[k].max()) + 1) for k in backends if k in lab),
                                   agree])

    def spread(key, op):
        v = [r[key] for (_, _, _, o), r in results.items() if o == op]
        m = [r[key.replace('_ratio', '_median_ratio')] for (_, _, _, o), r in results.items()
             if o == op]
        return min(v), (f'best-of: min {min(v):.2f}x, median {float(np.median(v)):.2f}x, '
                        f'max {max(v):.2f}x; medians of the runs: min {min(m):.2f}x')

    target_rows = []
    for op in ops:
        lo, text = spread('fuzzy_ratio', op)
        target_rows.append([f"our FuzzyART {op} >= artlib's fastest backend (every configuration)",
                            text, verdict(lo >= 1.0)])
    for op in ops:
        lo, text = spread('shadow_ratio', op)
        target_rows.append([f"our ShadowedART {op} >= artlib's fastest FuzzyART (every "
                            'configuration; shadow transform' + (' + CCS' if op == 'fit' else '')
                            + ' included)', text, verdict(lo >= 1.0)])
    target_rows.append(
        [
            "our FuzzyART labels == artlib's labels (every configuration, fit and "
            'learn, every backend run)',
            'all equal' if all_equal else 'differences, see table',
            verdict(all_equal),
        ]
    )
    head = (['grids', 'rho', 'beta', 'operation', 'ours fuzzy /s', 'ours shadowed /s']
            + [f'{k} /s' for k in backends]
            + ['fuzzy / fastest artlib', 'shadowed / fastest artlib',
               'fuzzy / shadowed vs fastest artlib, medians of the runs',
               'classes ours / artlib', 'labels equal (classify: agreement)'])
    body = '\n'.join([
        f'Samples per second of one whole fit, and of one-sample learn and classify calls '
        f'over every sample of the set on a model fitted on it: best of '
        f"{'/'.join(str(k) for k in sorted(runs_of))} timed runs per contender (at least "
        f'{repeats} on 64x64, {4 * repeats} on 20x20), and beside it the ratio of the '
        "runs' medians. Every contender has the same number of timed runs, none has an "
        'untimed '
        'warm-up run of its own (one shared warm-up of every kernel and backend on 4 grids '
        'before the first configuration), and the runs interleave in a carry-over balanced '
        'order (balanced_order: each contender runs right after every other contender equally '
        'often, so none is the one that always starts cold after a given other); the '
        f'verdicts are on the best-of ratios. alpha = {ALPHA}. '
        + ("Quick mode: 300 of the 2,000 64x64 grids, artlib's python backend on the 20x20 "
           'set only. ' if quick else '')
        + 'Backends: ' + ', '.join(backends) + '. ' + ' '.join(notes)
        + f' BLAS: {blas_info()}.', '',
        md_table(head, rows), '', md_table(['target', 'measured', 'verdict'], target_rows)])
    report('ART speed: ours vs artlib FuzzyART', body, 'bench.art_speed', write)
    return results


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument('--quick', action='store_true')
    ap.add_argument('--repeats', type=int)
    ap.add_argument('--no-write', action='store_true')
    a = ap.parse_args(argv)
    run(a.quick, a.repeats, not a.no_write)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
