"""The run scripts' git tooling (``runs/_common.py``; the library never runs git): the NS batches'
per-case commits and the commit a benchmark ran at."""

import subprocess

import pytest

from script_loader import load_script

_common = load_script("_common")


def test_git_commit_commits_only_the_given_paths(tmp_path):
    def git(*args):
        return subprocess.run(["git", *args], cwd=tmp_path, check=True, capture_output=True,
                              text=True).stdout

    git_commit = _common.git_commit
    git("init", "-q")
    git("config", "user.name", "test")
    git("config", "user.email", "test@example.com")
    (tmp_path / "records").mkdir()
    (tmp_path / "records" / "case1.json").write_text("{}\n")
    (tmp_path / "other.txt").write_text("not mine\n")
    assert git_commit([tmp_path / "records"], "record case 1", cwd=tmp_path) is True
    assert git("log", "--format=%s").strip() == "record case 1"
    assert git("ls-files").split() == ["records/case1.json"]
    assert _common.head_commit(tmp_path) == git("rev-parse", "--short", "HEAD").strip()
    # nothing new: no empty commit
    assert git_commit([tmp_path / "records"], "again", cwd=tmp_path) is False
    assert git("rev-list", "--count", "HEAD").strip() == "1"
    with pytest.raises(RuntimeError, match="git commit of"):
        git_commit([tmp_path / "missing"], "bad path", cwd=tmp_path)
    assert _common.commit_or_warn([tmp_path / "missing"], "bad path", cwd=tmp_path) is False


def test_head_commit_outside_a_checkout_is_none(tmp_path):
    assert _common.head_commit(tmp_path) is None
