"""What the run scripts record beside their numbers (``marsflap.campaign.run_outputs``) and the NS
batches' stop time (``marsflap.campaign.batch.parse_stop_at``)."""

import csv
import json

import numpy as np
import pytest

from marsflap.campaign.batch import parse_stop_at
from marsflap.campaign.run_outputs import relative_path, run_context, write_csv, write_json


def test_relative_path_inside_and_outside_the_root(tmp_path):
    root = tmp_path / "repo"
    (root / "runs" / "results").mkdir(parents=True)
    inside = root / "runs" / "results" / "a.csv"
    assert relative_path(inside, root) == "runs/results/a.csv"
    # a path spelled through '..' still resolves inside the root
    assert relative_path(root / "runs" / ".." / "runs" / "results" / "a.csv", root) == "runs/results/a.csv"
    outside = tmp_path / "elsewhere" / "b.csv"
    assert relative_path(outside, root) == str(outside.resolve())


def test_parse_stop_at():
    assert parse_stop_at(None) is None
    t = parse_stop_at("23:59")
    assert isinstance(t, float)
    assert parse_stop_at("00:00") < t
    for bad in ("24:00", "12:60", "noon", "12", "-1:30"):
        with pytest.raises(ValueError, match=r"stop-at = .* HH:MM"):
            parse_stop_at(bad)


def test_csv_and_json_writers_keep_the_values(tmp_path):
    write_csv(tmp_path / "a.csv", {"x": np.array([1.0, 2.5e-7]), "ok": [True, False]}, order=["ok", "x"])
    rows = list(csv.DictReader(open(tmp_path / "a.csv")))
    assert rows == [{"ok": "True", "x": "1"}, {"ok": "False", "x": "2.5e-07"}]
    write_json(tmp_path / "a.json", {"v": np.float64(0.1), "n": np.int64(3)})
    assert json.loads((tmp_path / "a.json").read_text()) == {"v": 0.1, "n": 3}


def test_run_context_records_the_commit_it_is_given():
    assert run_context("default", "abc1234")["git_commit"] == "abc1234"
    assert "git_commit" not in run_context("default")
