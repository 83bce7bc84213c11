"""A study as a plan run by the batch runner: cases with their own settings, records matched by case
directory (design and settings) or by settings, the read-back of a plan without creating anything,
the records-so-far callback and the strict-JSON results.  Unsupported designs fail before OpenFOAM is
needed, so nothing here runs the solver."""

import dataclasses
import math

import pytest

from marsflap.campaign.batch import Case, recorded, run_batch
from marsflap.campaign.designs import designs_from_cases
from marsflap.cfd.settings import RunSettings

TINY, COARSE = RunSettings(level="tiny", n_periods=2), RunSettings(level="coarse", n_periods=2)


@pytest.fixture(scope="module")
def bad():
    good = designs_from_cases([{"mass": 0.01, "aspect_ratio": 4.0, "reduced_frequency": 0.2}])[0]
    return dataclasses.replace(good, c=good.c * 100, label="unsupported")        # AR 0.04: refused


def test_cases_with_their_own_settings_and_the_records_so_far(tmp_path, bad):
    plan = [Case("a_tiny", bad, {}, TINY), Case("b_coarse", bad, {}, COARSE)]
    updates = []
    recs, s = run_batch(plan, None, tmp_path / "c", tmp_path / "r", progress=False,
                        on_update=lambda r: updates.append(list(r)))
    assert s["ran"] == 2 and s["failed"] == 2 and s["ran_ids"] == ["a_tiny", "b_coarse"]
    assert [recs[i]["settings"]["level"] for i in ("a_tiny", "b_coarse")] == ["tiny", "coarse"]
    assert updates == [["a_tiny"], ["a_tiny", "b_coarse"]]
    # the second call reads both back (failed ones are kept unless retried) and runs nothing
    recs2, s2 = run_batch(plan, None, tmp_path / "c", tmp_path / "r", progress=False)
    assert s2["ran"] == 0 and s2["skipped_failed"] == ["a_tiny", "b_coarse"] and recs2 == recs
    with pytest.raises(ValueError, match="settings = None needs every case to carry its own settings"):
        run_batch([Case("x", bad)], None, tmp_path / "c", tmp_path / "r", progress=False)


def test_records_match_by_case_directory_or_by_settings(tmp_path, bad):
    run_batch([Case("k", bad, {}, TINY)], None, tmp_path / "c", tmp_path / "r", progress=False)
    other = dataclasses.replace(bad, R=bad.R * 1.5, label="another design")
    # the same settings: 'settings' reads the record back, 'case_dir' sees another design and reruns
    assert list(recorded([Case("k", other, {}, TINY)], None, tmp_path / "r")) == ["k"]
    assert recorded([Case("k", other, {}, TINY)], None, tmp_path / "r", match="case_dir") == {}
    assert list(recorded([Case("k", bad, {}, TINY)], None, tmp_path / "r", match="case_dir")) == ["k"]
    _, s = run_batch([Case("k", other, {}, TINY)], None, tmp_path / "c", tmp_path / "r", match="case_dir",
                     limit=0, progress=False)
    assert s["pending"] == 1
    with pytest.raises(ValueError, match="match = 'design' is unknown; allowed: settings, case_dir"):
        run_batch([Case("k", bad, {}, TINY)], None, tmp_path / "c", tmp_path / "r", match="design")


def test_read_back_of_a_plan_creates_nothing(tmp_path, bad):
    assert recorded([Case("k", bad, {}, TINY)], None, tmp_path / "none") == {}
    assert not (tmp_path / "none").exists()


def test_results_are_recorded_without_non_finite_numbers():
    from marsflap.cfd.write_and_run import finite_results           # the one write-then-run step's
    res = finite_results({"CL_mean": 1.2, "lift_to_weight": math.nan, "x": math.inf, "log": "...", "n": 3})
    assert res == {"CL_mean": 1.2, "n": 3}


def test_case_directory_is_named_from_the_design_and_its_settings(tmp_path, bad):
    c = Case("k", bad, {}, TINY)
    assert c.case_dir(tmp_path) == tmp_path / bad.case_name(TINY.identity())
    assert Case("k", bad).case_dir(tmp_path, COARSE).name == bad.case_name(COARSE.identity())
    assert c.case_dir(tmp_path).name != Case("k", bad, {}, COARSE).case_dir(tmp_path).name
