# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
report.md: the paper's claims of section 4 side by side with this run's measurements.

Every number in the report comes from the `summary` of results.json (itself
computed from the episode list), so the report can be checked against the file.
A run over several seeds gets the same claims as mean +/- sd, one row per seed
and per test set (render_seeds_report).
"""

from __future__ import annotations

from pathlib import Path

PAPER = {
    'classes_organized': '15',
    'classes_random': '15',
    'partitions_identical': 'yes (15 classes in both runs)',
    'k_max_sample_random': 'about 65',
    'k_plateau_sample_random': 'by 65, then stable',
    'new_classes_test': '3',
    'solved_from_experience_test': '17 of 20 (all but the 3 new classes)',
    'path_first': 'not reported',
    'path_experience': 'not reported ("a minimum number of faults")',
}

ROW_LABELS = {
    'classes_organized': 'Classes formed, organised order (134 samples)',
    'classes_random': 'Classes formed, random order (134 samples)',
    'partitions_identical': 'Same partition in both orders (adjusted Rand index)',
    'k_max_sample_random': 'Sample at which k first reaches its maximum, random order',
    'k_plateau_sample_random': 'Sample at which k first reaches 95 % of its maximum, random order',
    'new_classes_test': 'New classes on the 20 random structures',
    'solved_from_experience_test': 'Random structures solved from experience without searching',
    'path_first': 'Mean path length / shortest path, first encounter (new class)',
    'path_experience': 'Mean path length / shortest path, with experience (stored plan followed)',
}


def fmt(value, digits: int = 3) -> str:
    """Numbers as the report prints them (and as tests parse them back)."""
    if value is None:
        return 'n/a'
    if isinstance(value, bool):
        return 'yes' if value else 'no'
    if isinstance(value, int):
        return str(value)
    return f'{float(value):.{digits}f}'


def measurements(summary: dict) -> dict[str, str]:
    """Row id -> this run's cell, from the results.json summary."""
    ph = summary.get('phases', {})
    org, rnd, test = (ph.get(p, {}) for p in ('train-organized', 'train-random', 'test'))
    agree = summary.get('partition_agreement')
    pos = summary.get('path_over_shortest', {})
    cells = {
        'classes_organized': fmt(org.get('classes')),
        'classes_random': fmt(rnd.get('classes')),
        'partitions_identical': (
            'n/a'
            if agree is None
            else f"{fmt(agree['identical'])} (ARI " f"{fmt(agree['adjusted_rand_index'])})"
        ),
        'k_max_sample_random': (
            f"{fmt(rnd.get('k_max_sample'))} (k max {fmt(rnd.get('k_max'))})"
            if rnd.get('episodes')
            else 'n/a'
        ),
        'k_plateau_sample_random': (
            fmt(rnd.get('k_plateau_sample')) if rnd.get('episodes') else 'n/a'
        ),
        'new_classes_test': fmt(test.get('new_classes')),
        'solved_from_experience_test': (
            f"{fmt(test.get('solved_from_experience'))} of " f"{fmt(test.get('episodes'))}"
            if test.get('episodes')
            else 'n/a'
        ),
        'path_first': (
            f"{fmt(pos.get('first_encounter'))} "
            f"(n={fmt(pos.get('first_encounter_solved', 0))})"
        ),
        'path_experience': (
            f"{fmt(pos.get('with_experience'))} "
            f"(n={fmt(pos.get('with_experience_solved', 0))})"
        ),
    }
    return cells


def differences(summary: dict) -> list[str]:
    """Plain sentences on where this run differs from the paper."""
    ph = summary.get('phases', {})
    org, rnd, test = (ph.get(p, {}) for p in ('train-organized', 'train-random', 'test'))
    out = []
    for name, s in (('organised', org), ('random', rnd)):
        if s.get('episodes') and s.get('classes') != 15:
            out.append(f"The {name}-order training formed {s['classes']} classes, "
                       f"not the paper's 15.")
    agree = summary.get('partition_agreement')
    if agree is not None and not agree['identical']:
        out.append(f'The two training orders did not give the same partition '
                   f"(adjusted Rand index {fmt(agree['adjusted_rand_index'])}; 1 means "
                   f'identical).')
    if rnd.get('episodes') and not 50 <= rnd.get('k_max_sample', 0) <= 80:
        out.append(f'In the random-order run k first reached its maximum at sample '
                   f"{rnd['k_max_sample']}, not about 65.")
    if rnd.get('episodes') and rnd.get('k_plateau_sample', 0) > 70:
        out.append(f'In the random-order run k first came within 5 % of its maximum at sample '
                   f"{rnd['k_plateau_sample']}, not by about 65.")
    if test.get('episodes'):
        if test.get('new_classes') != 3:
            out.append(f"The experienced robot created {test['new_classes']} new classes on the "
                       f'random set, not 3.')
        unsolved = test['episodes'] - test['solved_from_experience']
        if unsolved > test.get('new_classes', 0):
            out.append(f"{unsolved} of {test['episodes']} random structures were not solved from "
                       f'experience without searching (the paper: only the new classes).')
    return out


def render_report(summary: dict, figures: list[str] | None = None) -> str:
    """Return the markdown text of report.md."""
    cells = measurements(summary)
    lines = ['# artplan experiment: paper section 4 vs this run', '']
    meta = [f"engine `{summary.get('engine', '?')}`", f"seed {summary.get('seed', '?')}"]
    if summary.get('wall_time_s') is not None:
        meta.append(f"wall time {fmt(summary['wall_time_s'], 1)} s")
    lines += ['Run: ' + ', '.join(meta) + '.', '']
    lines += ['| Claim | Paper | This run |', '| --- | --- | --- |']
    for key, label in ROW_LABELS.items():
        lines.append(f'| {label} | {PAPER[key]} | {cells[key]} |')
    lines += ['', '## Where this run differs from the paper', '']
    diffs = differences(summary)
    lines += [f'- {d}' for d in diffs] if diffs else ['- Nowhere in the measured rows.']
    lines += ['', '## Per phase', '',
              '| Phase | Episodes | Reached goal | Classes at start | New classes | Classes at '
              'end '
              '| Used a plan | Searched | Solved from experience | k final | k max (sample) '
              '| Collisions | k plateau (sample) |',
              '| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |']
    for phase, s in summary.get('phases', {}).items():
        if not s.get('episodes'):
            continue
        lines.append(
            f"| {phase} | {s['episodes']} | {s['reached_goal']} | {s['classes_at_start']} "
            f"| {s['new_classes']} | {s['classes']} | {s['used_plan']} | {s['searched']} "
            f"| {s['solved_from_experience']} | {fmt(s['k_final'])} "
            f"| {fmt(s['k_max'])} ({s['k_max_sample']}) | {s['collisions']} "
            f"| {s['k_plateau_sample']} |")
    lines += ['', 'Definitions: a sample number is the 1-based position in its phase; '
              '"solved from experience" = followed a stored plan, never searched, reached the '
              "goal; the k plateau is the first sample with k >= 95 % of the phase's maximum; "
              'path ratios are over episodes that reached the goal, using the breadth-first '
              'shortest path; k is eqs. 15-16 as read in docs/paper-readings.md. The paper '
              'reports no '
              'path-length numbers, only the k curves.', '']
    lines += _test_sets_table(summary.get('test_sets', {}))
    lines += _figures(figures)
    return '\n'.join(lines)


def _figures(figures) -> list[str]:
    if not figures:
        return []
    return (['## Figures', ''] + [f'![{Path(f).stem}]({Path(f).name})' for f in figures] + [''])


def _test_sets_table(sets: dict) -> list[str]:
    """One row per test set (each from the random-order run's knowledge)."""
    if not sets:
        return []
    lines = ['## Test sets', '',
             'Each test set starts from the knowledge of the random-order training run.', '',
             '| Test set | Episodes | Reached goal | New classes | Solved from experience | '
             'Searched '
             '| k plateau (sample) |',
             '| --- | --- | --- | --- | --- | --- | --- |']
    for name, s in sets.items():
        if s.get('episodes'):
            lines.append(f"| {name} | {s['episodes']} | {s['reached_goal']} | {s['new_classes']} "
                         f"| {s['solved_from_experience']} | {s['searched']} "
                         f"| {s['k_plateau_sample']} |")
    return lines + ['']


def pm(mean, sd, digits: int = 3) -> str:
    """Mean +/- sd as the multi-seed report prints it ("n/a" parts for nulls)."""
    return f'{fmt(mean, digits)} ± {fmt(sd, digits)}'


def _get(d: dict | None, *keys):
    for k in keys:
        if not isinstance(d, dict):
            return None
        d = d.get(k)
    return d


def spread_measurements(summary: dict) -> dict[str, str]:
    """Row id -> "mean ± sd" cell over the seeds of a multi-seed summary."""
    mean, sd = summary.get('mean', {}), summary.get('sd', {})
    per = summary.get('per_seed', [])
    identical = sum(1 for s in per if _get(s, 'partition_agreement', 'identical'))

    def cell(*keys) -> str:
        return pm(_get(mean, *keys), _get(sd, *keys))

    org, rnd, test = (('phases', p) for p in ('train-organized', 'train-random', 'test'))
    return {
        'classes_organized': cell(*org, 'classes'),
        'classes_random': cell(*rnd, 'classes'),
        'partitions_identical': (f"ARI {cell('partition_agreement', 'adjusted_rand_index')}; "
                                 f'identical in {identical} of {len(per)} seeds'),
        'k_max_sample_random': f"{cell(*rnd, 'k_max_sample')} (k max {cell(*rnd, 'k_max')})",
        'k_plateau_sample_random': cell(*rnd, 'k_plateau_sample'),
        'new_classes_test': cell(*test, 'new_classes'),
        'solved_from_experience_test': (f"{cell(*test, 'solved_from_experience')} of "
                                        f"{fmt(_get(mean, *test, 'episodes'), 0)}"),
        'path_first': cell('path_over_shortest', 'first_encounter'),
        'path_experience': cell('path_over_shortest', 'with_experience'),
    }


def render_seeds_report(summary: dict, figures: list[str] | None = None) -> str:
    """report.md of a multi-seed run: claims as mean ± sd, per-seed rows, per-test-set rows."""
    per = summary.get('per_seed', [])
    cells = spread_measurements(summary)
    lines = ['# artplan experiment: paper section 4 vs this run, over seeds', '']
    meta = [f"engine `{summary.get('engine', '?')}`",
            f"seeds {', '.join(str(s) for s in summary.get('seeds', []))}"]
    if summary.get('wall_time_s') is not None:
        meta.append(f"wall time {fmt(summary['wall_time_s'], 1)} s")
    lines += ['Run: ' + ', '.join(meta) + '. Each seed seeds the planners and the random '
              'training order; its own files are in seed-<n>/. Cells are mean ± sample sd '
              '(n - 1) over the seeds.', '']
    lines += [f'| Claim | Paper | Mean ± sd over {len(per)} seeds |', '| --- | --- | --- |']
    for key, label in ROW_LABELS.items():
        lines.append(f'| {label} | {PAPER[key]} | {cells[key]} |')
    names = list(summary.get('mean', {}).get('test_sets', {}))
    lines += ['', '## Per seed', '',
              '| Seed | Classes, organised | Classes, random | ARI | k max sample, random '
              '| k plateau sample, random | '
              + ' | '.join(f'New classes / solved from experience, {n}' for n in names)
              + ' | Path / shortest, first encounter | Path / shortest, with experience |',
              '| ' + ' | '.join(['---'] * (8 + len(names))) + ' |']
    for s in per:
        ph = s.get('phases', {})
        sets = s.get('test_sets', {})
        lines.append(
            f"| {s.get('seed')} | {fmt(_get(ph, 'train-organized', 'classes'))} "
            f"| {fmt(_get(ph, 'train-random', 'classes'))} "
            f"| {fmt(_get(s, 'partition_agreement', 'adjusted_rand_index'))} "
            f"| {fmt(_get(ph, 'train-random', 'k_max_sample'))} "
            f"| {fmt(_get(ph, 'train-random', 'k_plateau_sample'))} | "
            + ' | '.join(f"{fmt(_get(sets, n, 'new_classes'))} / "
                         f"{fmt(_get(sets, n, 'solved_from_experience'))}" for n in names)
            + f" | {fmt(_get(s, 'path_over_shortest', 'first_encounter'))} "
              f"| {fmt(_get(s, 'path_over_shortest', 'with_experience'))} |")
    if names:
        lines += ['', '## Test sets, mean ± sd over the seeds', '',
                  'Each test set starts from the knowledge of the random-order training run.', '',
                  '| Test set | Episodes | Reached goal | New classes | Solved from experience '
                  '| Searched |', '| --- | --- | --- | --- | --- | --- |']
        for n in names:
            def c(key, n=n):
                return pm(_get(summary, 'mean', 'test_sets', n, key),
                          _get(summary, 'sd', 'test_sets', n, key))
            lines.append(f"| {n} | {fmt(_get(summary, 'mean', 'test_sets', n, 'episodes'), 0)} "
                         f"| {c('reached_goal')} | {c('new_classes')} "
                         f"| {c('solved_from_experience')} | {c('searched')} |")
    lines += ['', 'Definitions as in a single-seed report.md (docs/paper-readings.md part 3); '
              'the figures draw the mean over the seeds as a line and mean ± sd as a band.', '']
    lines += _figures(figures)
    return '\n'.join(lines)


README_BEGIN = '<!-- results: begin (scripts/readme_results.py) -->'
README_END = '<!-- results: end -->'


def replace_readme_block(readme: str, block: str) -> str:
    """Return the README text with its results block (between the markers) replaced by `block`."""
    head, sep, rest = readme.partition(README_BEGIN)
    _, sep2, tail = rest.partition(README_END)
    if not sep or not sep2:
        raise ValueError(f'README has no results markers ({README_BEGIN} ... {README_END})')
    return f'{head}{README_BEGIN}\n{block}\n{README_END}{tail}'


def readme_results_block(summary: dict) -> str:
    """
    Return the README's results block for a multi-seed summary.

    The command, the claims as
    mean +/- sd, and each test set's new classes and solved-from-experience counts.
    """
    per = summary.get('per_seed', [])
    cells = spread_measurements(summary)
    lines = [f"Command: `{summary.get('readme_command', '?')}` (engine "
             f"`{summary.get('engine', '?')}`, seeds "
             f"{', '.join(str(s) for s in summary.get('seeds', []))}, "
             f"{fmt(summary.get('wall_time_s'), 1)} s). Cells are mean ± sd over the seeds; "
             'docs/results/report.md has the per-seed rows.', '',
             f'| Claim | Paper | Mean ± sd over {len(per)} seeds |', '| --- | --- | --- |']
    for key, label in ROW_LABELS.items():
        lines.append(f'| {label} | {PAPER[key]} | {cells[key]} |')
    names = list(summary.get('mean', {}).get('test_sets', {}))
    if names:
        lines += ['', '| Test set (20 structures) | New classes | Solved from experience '
                  '| Reached goal |', '| --- | --- | --- | --- |']
        for n in names:
            def c(key, n=n):
                return pm(_get(summary, 'mean', 'test_sets', n, key),
                          _get(summary, 'sd', 'test_sets', n, key), 2)
            lines.append(f"| {n} | {c('new_classes')} | {c('solved_from_experience')} "
                         f"| {c('reached_goal')} |")
    return '\n'.join(lines)


def parse_report_table(text: str) -> dict[str, str]:
    """Row id -> 'This run' cell of the claims table (for tests and tools)."""
    by_label = {v: k for k, v in ROW_LABELS.items()}
    out = {}
    for line in text.splitlines():
        parts = [p.strip() for p in line.strip().strip('|').split('|')]
        if len(parts) == 3 and parts[0] in by_label:
            out[by_label[parts[0]]] = parts[2]
    return out


def write_report(path: str | Path, summary: dict, figures: list[str] | None = None) -> Path:
    """report.md of a single-seed summary, or of a multi-seed one (it has `per_seed`)."""
    path = Path(path)
    render = render_seeds_report if 'per_seed' in summary else render_report
    path.write_text(render(summary, figures), encoding='utf-8')
    return path
