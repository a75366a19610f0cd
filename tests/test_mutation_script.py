"""benchmarks/mutation.py: its options, refusals and report bookkeeping, without running mutmut (issue 16)."""

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("flexlv_mutation_script", ROOT / "benchmarks" / "mutation.py")
mutation = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(mutation)

SURVIVOR = "flexlv.trajectory.x_ascent__mutmut_1"
OTHER = "flexlv.trajectory.x_ascent__mutmut_2"


@pytest.mark.parametrize("argv, needle", [
    (["--modules", "nosuch"], "--modules: unknown module(s) ['nosuch']"),
    (["--modules", " , "], "--modules: unknown module(s)"),
    (["--max-children", "0"], "--max-children must be >= 1"),
    (["--max-children", "-3"], "--max-children must be >= 1"),
    (["--report-only"], "--report-only needs --workdir"),
    (["--names", SURVIVOR], "--names only selects mutants for --recheck; add --recheck"),
])
def test_bad_options_exit_2_naming_the_option(argv, needle, capsys, monkeypatch):
    def no_scratch(**kw):
        raise AssertionError("a refused command must not make a scratch directory")

    monkeypatch.setattr(mutation.tempfile, "mkdtemp", no_scratch)
    assert mutation.main(argv) == 2
    assert needle in capsys.readouterr().err


def test_a_workdir_that_is_neither_empty_nor_a_run_is_refused(tmp_path, capsys):
    (tmp_path / "mine.txt").write_text("keep me")
    assert mutation.main(["--modules", "trajectory", "--workdir", str(tmp_path)]) == 2
    assert "is neither empty nor an earlier run's directory" in capsys.readouterr().err
    assert (tmp_path / "mine.txt").read_text() == "keep me"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.txt"]


def test_equivalents_are_read_from_every_module_file_and_bad_files_are_named(tmp_path, monkeypatch):
    bench = tmp_path / "benchmarks"
    bench.mkdir()
    monkeypatch.setattr(mutation, "ROOT", tmp_path)
    monkeypatch.setattr(mutation, "EQUIVALENT_FILE", bench / "mutation-equivalent.json")
    (bench / "mutation-equivalent.json").write_text(json.dumps({SURVIVOR: "reason one"}))
    (bench / "mutation-equivalent-trajectory.json").write_text(json.dumps({OTHER: "reason two"}))
    assert mutation.equivalents() == {SURVIVOR: "reason one", OTHER: "reason two"}
    for text, needle in (("{not json", "not valid JSON"), ("[1, 2]", "must map each mutant name"),
                         (json.dumps({OTHER: ""}), "must map each mutant name")):
        (bench / "mutation-equivalent-trajectory.json").write_text(text)
        with pytest.raises(mutation.MutationError, match="benchmarks/mutation-equivalent-trajectory.json: " + needle):
            mutation.equivalents()


def test_kill_files_come_first_and_missing_test_files_are_named(monkeypatch):
    tests = mutation.tests_of(["trajectory"])
    assert tests[0] == "tests/test_mutation_kills_trajectory.py"
    assert "tests/test_trajectory.py" in tests and len(tests) == len(set(tests))
    monkeypatch.setitem(mutation.MODULES, "ghost", (["src/flexlv/ghost.py"], ["test_ghost"]))
    with pytest.raises(mutation.MutationError, match="missing test files: tests/test_ghost.py"):
        mutation.tests_of(["ghost"])


@pytest.fixture
def fake_run(tmp_path, monkeypatch):
    """A work directory of a 'run' whose verdicts are given here (mutmut is not run)."""
    (tmp_path / "mutants").mkdir()
    verdicts = {SURVIVOR: "survived", OTHER: "survived", "flexlv.trajectory.x_ascent__mutmut_3": "killed"}
    monkeypatch.setattr(mutation, "statuses", lambda work: dict(verdicts))
    monkeypatch.setattr(mutation, "diffs_of", lambda work, names: dict.fromkeys(names, ""))
    monkeypatch.setattr(mutation, "equivalents", lambda: {OTHER: "a reason"})
    return tmp_path


def test_recorded_recheck_kills_count_in_every_report(fake_run, tmp_path_factory):
    out = tmp_path_factory.mktemp("out") / "report.json"
    argv = ["--modules", "trajectory", "--workdir", str(fake_run), "--report-only", "--out", str(out)]
    assert mutation.main(argv) == 1  # SURVIVOR is neither killed nor explained
    report = json.loads(out.read_text())
    assert report["n_unexplained"] == 1 and [s["mutant"] for s in report["survivors"]] == [SURVIVOR, OTHER]
    (fake_run / "recheck.json").write_text(json.dumps({SURVIVOR: "tests/test_x.py::test_y"}))
    assert mutation.main(argv) == 0
    report = json.loads(out.read_text())
    assert report["killed_on_recheck"] == {SURVIVOR: "tests/test_x.py::test_y"}
    assert report["total"]["mutants"] == 3 and report["total"]["killed"] == 2
    assert report["total"]["recheck_kills"] == 1 and report["n_unexplained"] == 0


def test_recheck_names_must_be_mutants_of_the_run(fake_run, capsys):
    argv = ["--modules", "trajectory", "--workdir", str(fake_run), "--report-only", "--recheck", "--names",
            f"{SURVIVOR},flexlv.nosuch__mutmut_9"]
    assert mutation.main(argv) == 2
    assert "--names: not mutants of this run: flexlv.nosuch__mutmut_9" in capsys.readouterr().err


def test_recheck_runs_only_unexplained_unrecorded_survivors(fake_run, monkeypatch):
    seen = []

    def fake_recheck(work, mutants, tests, max_children, killed):
        seen.append(list(mutants))
        return dict(killed, **{m: "tests/test_mutation_kills_trajectory.py::test_k" for m in mutants})

    monkeypatch.setattr(mutation, "recheck", fake_recheck)
    argv = ["--modules", "trajectory", "--workdir", str(fake_run), "--report-only", "--recheck",
            "--out", str(fake_run / "report.json")]
    assert mutation.main(argv) == 0
    assert seen == [[SURVIVOR]]  # OTHER is equivalent, mutmut_3 was killed by mutmut
