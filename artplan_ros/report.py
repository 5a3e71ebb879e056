"""report.md: the paper's claims of section 4 side by side with this run's measurements.

Every number in the report comes from the `summary` of results.json (itself
computed from the episode list), so the report can be checked against the file.
"""

from __future__ import annotations

from pathlib import Path

PAPER = {
    "classes_organized": "15",
    "classes_random": "15",
    "partitions_identical": "yes (15 classes in both runs)",
    "k_max_sample_random": "about 65",
    "new_classes_test": "3",
    "solved_from_experience_test": "17 of 20 (all but the 3 new classes)",
    "path_first": "not reported",
    "path_experience": "not reported (\"a minimum number of faults\")",
}

ROW_LABELS = {
    "classes_organized": "Classes formed, organised order (134 samples)",
    "classes_random": "Classes formed, random order (134 samples)",
    "partitions_identical": "Same partition in both orders (adjusted Rand index)",
    "k_max_sample_random": "Sample at which k first reaches its maximum, random order",
    "new_classes_test": "New classes on the 20 random structures",
    "solved_from_experience_test": "Random structures solved from experience without searching",
    "path_first": "Mean path length / shortest path, first encounter (new class)",
    "path_experience": "Mean path length / shortest path, with experience (stored plan followed)",
}


def fmt(value, digits: int = 3) -> str:
    """Numbers as the report prints them (and as tests parse them back)."""
    if value is None:
        return "n/a"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    return f"{float(value):.{digits}f}"


def measurements(summary: dict) -> dict[str, str]:
    """Row id -> this run's cell, from the results.json summary."""
    ph = summary.get("phases", {})
    org, rnd, test = (ph.get(p, {}) for p in ("train-organized", "train-random", "test"))
    agree = summary.get("partition_agreement")
    pos = summary.get("path_over_shortest", {})
    cells = {
        "classes_organized": fmt(org.get("classes")),
        "classes_random": fmt(rnd.get("classes")),
        "partitions_identical": ("n/a" if agree is None else
                                 f"{fmt(agree['identical'])} (ARI {fmt(agree['adjusted_rand_index'])})"),
        "k_max_sample_random": (f"{fmt(rnd.get('k_max_sample'))} (k max {fmt(rnd.get('k_max'))})"
                                if rnd.get("episodes") else "n/a"),
        "new_classes_test": fmt(test.get("new_classes")),
        "solved_from_experience_test": (f"{fmt(test.get('solved_from_experience'))} of "
                                        f"{fmt(test.get('episodes'))}" if test.get("episodes")
                                        else "n/a"),
        "path_first": (f"{fmt(pos.get('first_encounter'))} "
                       f"(n={fmt(pos.get('first_encounter_solved', 0))})"),
        "path_experience": (f"{fmt(pos.get('with_experience'))} "
                            f"(n={fmt(pos.get('with_experience_solved', 0))})"),
    }
    return cells


def differences(summary: dict) -> list[str]:
    """Plain sentences on where this run differs from the paper."""
    ph = summary.get("phases", {})
    org, rnd, test = (ph.get(p, {}) for p in ("train-organized", "train-random", "test"))
    out = []
    for name, s in (("organised", org), ("random", rnd)):
        if s.get("episodes") and s.get("classes") != 15:
            out.append(f"The {name}-order training formed {s['classes']} classes, "
                       f"not the paper's 15.")
    agree = summary.get("partition_agreement")
    if agree is not None and not agree["identical"]:
        out.append(f"The two training orders did not give the same partition "
                   f"(adjusted Rand index {fmt(agree['adjusted_rand_index'])}; 1 means identical).")
    if rnd.get("episodes") and not 50 <= rnd.get("k_max_sample", 0) <= 80:
        out.append(f"In the random-order run k first reached its maximum at sample "
                   f"{rnd['k_max_sample']}, not about 65.")
    if test.get("episodes"):
        if test.get("new_classes") != 3:
            out.append(f"The experienced robot created {test['new_classes']} new classes on the "
                       f"random set, not 3.")
        unsolved = test["episodes"] - test["solved_from_experience"]
        if unsolved > test.get("new_classes", 0):
            out.append(f"{unsolved} of {test['episodes']} random structures were not solved from "
                       f"experience without searching (the paper: only the new classes).")
    return out


def render_report(summary: dict, figures: list[str] | None = None) -> str:
    """The markdown text of report.md."""
    cells = measurements(summary)
    lines = ["# artplan experiment: paper section 4 vs this run", ""]
    meta = [f"engine `{summary.get('engine', '?')}`", f"seed {summary.get('seed', '?')}"]
    if summary.get("wall_time_s") is not None:
        meta.append(f"wall time {fmt(summary['wall_time_s'], 1)} s")
    lines += ["Run: " + ", ".join(meta) + ".", ""]
    lines += ["| Claim | Paper | This run |", "| --- | --- | --- |"]
    for key, label in ROW_LABELS.items():
        lines.append(f"| {label} | {PAPER[key]} | {cells[key]} |")
    lines += ["", "## Where this run differs from the paper", ""]
    diffs = differences(summary)
    lines += [f"- {d}" for d in diffs] if diffs else ["- Nowhere in the measured rows."]
    lines += ["", "## Per phase", "",
              "| Phase | Episodes | Reached goal | Classes at start | New classes | Classes at end "
              "| Used a plan | Searched | Solved from experience | k final | k max (sample) "
              "| Collisions |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for phase, s in summary.get("phases", {}).items():
        if not s.get("episodes"):
            continue
        lines.append(
            f"| {phase} | {s['episodes']} | {s['reached_goal']} | {s['classes_at_start']} "
            f"| {s['new_classes']} | {s['classes']} | {s['used_plan']} | {s['searched']} "
            f"| {s['solved_from_experience']} | {fmt(s['k_final'])} "
            f"| {fmt(s['k_max'])} ({s['k_max_sample']}) | {s['collisions']} |")
    lines += ["", "Definitions: a sample number is the 1-based position in its phase; "
              "\"solved from experience\" = followed a stored plan, never searched, reached the "
              "goal; path ratios are over episodes that reached the goal, using the breadth-first "
              "shortest path; k is eqs. 15-16 as read in docs/paper-readings.md. The paper reports no "
              "path-length numbers, only the k curves.", ""]
    if figures:
        lines += ["## Figures", ""]
        lines += [f"![{Path(f).stem}]({Path(f).name})" for f in figures]
        lines.append("")
    return "\n".join(lines)


def parse_report_table(text: str) -> dict[str, str]:
    """Row id -> 'This run' cell of the claims table (for tests and tools)."""
    by_label = {v: k for k, v in ROW_LABELS.items()}
    out = {}
    for line in text.splitlines():
        parts = [p.strip() for p in line.strip().strip("|").split("|")]
        if len(parts) == 3 and parts[0] in by_label:
            out[by_label[parts[0]]] = parts[2]
    return out


def write_report(path: str | Path, summary: dict, figures: list[str] | None = None) -> Path:
    path = Path(path)
    path.write_text(render_report(summary, figures), encoding="utf-8")
    return path
