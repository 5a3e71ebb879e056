"""`artplan experiment --engine inprocess` on the embedded default: files, figures, report.

The report's numbers are parsed back and compared with results.json, and the
summary in results.json with what the episode list itself says.
"""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image
from sklearn.metrics import adjusted_rand_score

from artplan_ros.cli import main
from artplan_ros.report import ROW_LABELS, parse_report_table
from artplan_ros.core.persistence import load_knowledge
from artplan_ros.results import summarize

REPO = Path(__file__).resolve().parents[1]
FIGS = ("fig6_organized.png", "fig7_random.png", "fig8_experienced.png")


@pytest.fixture(scope="module")
def experiment(tmp_path_factory):
    out = tmp_path_factory.mktemp("experiment") / "out"
    rc = main(["experiment", "--engine", "inprocess", "--seed", "3", "--out", str(out)])
    assert rc == 0
    return out, json.loads((out / "results.json").read_text())


def _names(path: Path) -> list[str]:
    return [s["name"] for s in yaml.safe_load(path.read_text())["scenarios"]]


def test_writes_every_file(experiment):
    out, _ = experiment
    for name in ("results.json", "knowledge.csv", "report.md", *FIGS):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name


def test_phases_follow_the_protocol(experiment):
    _, doc = experiment
    eps = doc["episodes"]
    training = _names(REPO / "config/scenarios/training.yaml")
    random_set = _names(REPO / "config/scenarios/random.yaml")
    by = {p: [e for e in eps if e["phase"] == p] for p in ("train-organized", "train-random", "test")}
    assert [e["phase"] for e in eps] == (["train-organized"] * len(training)
                                         + ["train-random"] * len(training)
                                         + ["test"] * len(random_set))
    assert [e["scenario"] for e in by["train-organized"]] == training       # file order
    shuffled = [e["scenario"] for e in by["train-random"]]
    assert sorted(shuffled) == sorted(training) and shuffled != training    # a real permutation
    assert [e["scenario"] for e in by["test"]] == random_set
    for phase, sel in by.items():
        assert [e["index"] for e in sel] == list(range(len(sel))), phase
    # both trainings start from the network CCS initiated with the training structures
    # (no plans yet); the test robot is the organised one
    out, _ = experiment
    initiated = load_knowledge(out / "knowledge" / "initiated.json")
    n0 = initiated.n_classes
    assert 1 <= n0 <= len(training) // 4 and len(initiated.library) == 0
    for phase in ("train-organized", "train-random"):
        first = by[phase][0]
        assert first["n_classes"] == n0 + int(first["new_class"]) and not first["used_plan"], phase
    first = by["test"][0]
    assert first["n_classes"] == by["train-organized"][-1]["n_classes"] + int(first["new_class"])
    for e in eps:
        for key in ("index", "phase", "scenario", "paradigm", "class_id", "new_class", "used_plan",
                    "reached_goal", "path_length", "moves", "collisions", "total_reward",
                    "knowledge_level", "n_classes"):
            assert key in e, key


def test_summary_is_what_the_episodes_say(experiment):
    _, doc = experiment
    eps, s = doc["episodes"], doc["summary"]
    assert s == summarize(eps, **{k: v for k, v in s.items()
                                  if k not in ("episodes", "phases", "partition_agreement",
                                               "path_over_shortest")})
    for phase, ps in s["phases"].items():
        sel = [e for e in eps if e["phase"] == phase]
        assert ps["episodes"] == len(sel)
        assert ps["classes"] == sel[-1]["n_classes"]
        assert ps["new_classes"] == sum(e["new_class"] for e in sel)
        ks = [e["knowledge_level"] for e in sel]
        assert ps["k_max_sample"] == int(np.argmax(ks)) + 1
        assert ps["solved_from_experience"] == sum(
            1 for e in sel if e["used_plan"] and not e["searched"] and e["reached_goal"])
    org = {e["scenario"]: e["class_id"] for e in eps if e["phase"] == "train-organized"}
    rnd = {e["scenario"]: e["class_id"] for e in eps if e["phase"] == "train-random"}
    names = sorted(org)
    ari = adjusted_rand_score([org[n] for n in names], [rnd[n] for n in names])
    assert s["partition_agreement"]["adjusted_rand_index"] == pytest.approx(ari, abs=1e-12)


def _num(cell: str, i: int = 0) -> float:
    return float(re.findall(r"-?\d+(?:\.\d+)?", cell)[i])


def test_report_numbers_equal_results_json(experiment):
    out, doc = experiment
    s = doc["summary"]
    table = parse_report_table((out / "report.md").read_text())
    assert set(table) == set(ROW_LABELS)
    org, rnd, test = (s["phases"][p] for p in ("train-organized", "train-random", "test"))
    assert _num(table["classes_organized"]) == org["classes"]
    assert _num(table["classes_random"]) == rnd["classes"]
    agree = s["partition_agreement"]
    assert table["partitions_identical"].startswith("yes" if agree["identical"] else "no")
    assert _num(table["partitions_identical"]) == pytest.approx(agree["adjusted_rand_index"],
                                                                abs=5e-4)
    assert _num(table["k_max_sample_random"]) == rnd["k_max_sample"]
    assert _num(table["k_max_sample_random"], 1) == pytest.approx(rnd["k_max"], abs=5e-4)
    assert _num(table["new_classes_test"]) == test["new_classes"]
    assert _num(table["solved_from_experience_test"]) == test["solved_from_experience"]
    assert _num(table["solved_from_experience_test"], 1) == test["episodes"] == 20
    pos = s["path_over_shortest"]
    for key, name in (("path_first", "first_encounter"), ("path_experience", "with_experience")):
        if pos[name] is None:
            assert table[key].startswith("n/a")
        else:
            assert _num(table[key]) == pytest.approx(pos[name], abs=5e-4)
        assert int(re.search(r"n=(\d+)", table[key]).group(1)) == pos[f"{name}_solved"]


def test_knowledge_csv_matches_episodes(experiment):
    out, doc = experiment
    with open(out / "knowledge.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    eps = doc["episodes"]
    assert len(rows) == len(eps)
    for r, e in zip(rows, eps):
        assert (r["phase"], int(r["index"]), r["scenario"]) == (e["phase"], e["index"], e["scenario"])
        assert float(r["knowledge_level"]) == e["knowledge_level"]
        assert int(r["n_classes"]) == e["n_classes"]


@pytest.mark.parametrize("name", FIGS)
def test_figures_are_real_pngs(experiment, name):
    out, _ = experiment
    path = out / name
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with Image.open(path) as im:
        im.load()
        w, h = im.size
        px = np.asarray(im.convert("RGB"), dtype=float)
    assert w >= 400 and h >= 250
    assert px.std() > 10                                   # not a blank canvas
    colours = {tuple(c) for c in px.reshape(-1, 3)[::7].astype(int)}
    assert len(colours) > 20                                # axes, text, two curves
    # both curves are drawn: clearly blue-ish (k) and red-ish (N) pixels exist
    r, g, b = px[..., 0], px[..., 1], px[..., 2]
    assert ((b > r + 60) & (b > 120)).sum() > 200
    assert ((r > b + 60) & (r > 120)).sum() > 200


def test_experiment_is_reproducible_for_a_seed(experiment, tmp_path):
    _, doc = experiment
    out = tmp_path / "again"
    assert main(["experiment", "--engine", "inprocess", "--seed", "3", "--out", str(out)]) == 0
    again = json.loads((out / "results.json").read_text())
    assert again["episodes"] == doc["episodes"]
