import numpy as np
import pytest

from marsflap.surrogate.dataset import Dataset


def _small():
    return Dataset("demo", {"aspect_ratio": [2, 4, 6], "reduced_frequency": [0.2, 0.4, 0.6], "Re": [100, 1e3, 1e4]},
                   {"CL": [1.0, 1.1, 1.2], "CD": [np.nan, 2.0, np.nan]}, ["a", "b", "c"],
                   {"kind": "test", "solver": {"name": "none"}}, provenance={"wall_time_s": ["1", "2", "3"]})


def test_roundtrip_keeps_values_blanks_provenance_and_split(tmp_path):
    ds = _small()
    ds.make_split(1, seed=3)
    ds.save(tmp_path)
    back = Dataset.load(tmp_path / "demo.csv")
    np.testing.assert_array_equal(back.outputs["CL"], ds.outputs["CL"])
    assert np.isnan(back.outputs["CD"][0]) and back.outputs["CD"][1] == 2.0
    assert back.provenance["wall_time_s"] == ["1", "2", "3"]
    assert back.split == ds.split
    assert back.source == ds.source
    man = back.manifest()
    assert [v["name"] for v in man["inputs"]] == ["aspect_ratio", "reduced_frequency", "Re"]
    assert man["data_hash"].startswith("sha256:")


def test_edited_csv_is_detected(tmp_path):
    _small().save(tmp_path)
    p = tmp_path / "demo.csv"
    p.write_text(p.read_text().replace("1.1", "1.7"))
    with pytest.raises(ValueError, match="data_hash"):
        Dataset.load(p)


def test_split_is_by_case_and_reproducible():
    a, b = _small(), _small()
    assert a.make_split(1, 7) == b.make_split(1, 7)
    train, test = a.train_test()
    assert set(train.case_ids) | set(test.case_ids) == {"a", "b", "c"}
    assert not set(train.case_ids) & set(test.case_ids)


def test_shape_errors_and_duplicate_ids():
    with pytest.raises(ValueError, match="shape"):
        Dataset("x", {"Re": [1, 2]}, {"CL": [1]}, ["a", "b"], {})
    with pytest.raises(ValueError, match="unique"):
        Dataset("x", {"Re": [1, 2]}, {"CL": [1, 2]}, ["a", "a"], {})


def test_append_concatenates_cases():
    a = _small()
    b = Dataset("other", dict(a.inputs), dict(a.outputs), ["d", "e", "f"], {})
    both = a.append(b)
    assert both.n_cases == 6 and both.case_ids[-1] == "f"


def test_matched_cases_pairs_shared_ids_and_refuses_other_grids():
    a = _small()
    b = a.subset(["c", "a"])
    assert a.matched_cases(b) == [("c", 2, 0), ("a", 0, 1)]          # in b's order
    other = Dataset("moved", {"aspect_ratio": [2], "reduced_frequency": [0.2], "Re": [150]}, {"CL": [1.0]}, ["a"], {})
    with pytest.raises(ValueError, match="case a: Re is 100.0 in data set 'demo' but 150.0 in 'moved'"):
        a.matched_cases(other)
