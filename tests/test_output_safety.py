"""Output folders and files that cannot hurt the user (issue 11): every writing command on every folder case.

Independent check: the sha256 of every user file before and after each run, and the exact refusal (one line,
exit 2).  The tiny vehicle keeps the runs short; refusals happen before any computation.
"""

import hashlib
import os
from pathlib import Path

import pytest

from flexlv.cli import main
from flexlv.io.output import MANIFEST, output_folder

TINY_TOML = """[vehicle]
name = "tiny"
main_part = "core"

[[parts]]
name = "booster1"
length_m = 6.0
n_elements = 3
E_Pa = 72.0e9
A_m2 = 0.5454
I_m4 = 0.3215
density_kg_m3 = 2700.0
retained_modes = 6

[[parts]]
name = "core"
length_m = 24.0
n_elements = 12
E_Pa = 72.0e9
A_m2 = 1.2177
I_m4 = 1.5902
density_kg_m3 = 2700.0
retained_modes = 26

[[parts]]
name = "booster3"
length_m = 6.0
n_elements = 3
E_Pa = 72.0e9
A_m2 = 0.5454
I_m4 = 0.3215
density_kg_m3 = 2700.0
retained_modes = 6

[[joints]]
parts = ["booster1", "core"]
z_m = 2.0
type = "hinge"

[[joints]]
parts = ["booster1", "core"]
z_m = 6.0
type = "hinge"

[[joints]]
parts = ["booster3", "core"]
z_m = 2.0
type = "hinge"

[[joints]]
parts = ["booster3", "core"]
z_m = 6.0
type = "hinge"

[[engines]]
name = "F1"
part = "booster1"
z_m = 0.0
thrust_N = 1.484e6

[[engines]]
name = "F2"
part = "core"
z_m = 0.0
thrust_N = 2.9616e6

[[engines]]
name = "F3"
part = "booster3"
z_m = 0.0
thrust_N = 1.484e6

[[stations]]
name = "gimbal"
part = "core"
z_m = 0.0

[[stations]]
name = "nose"
part = "core"
z_m = 24.0

[[stations]]
name = "joint_lower"
part = "core"
z_m = 2.0

[[stations]]
name = "joint_upper"
part = "core"
z_m = 6.0

[trajectory]
gravity_m_s2 = 9.81
pitch_times_s = [0.0, 1.0, 6.0, 10.0]
pitch_theta_deg = [90.0, 90.0, 60.0, 60.0]
"""


@pytest.fixture(scope="session")
def tiny(tmp_path_factory):
    p = tmp_path_factory.mktemp("tiny") / "tiny.toml"
    p.write_text(TINY_TOML)
    return str(p)


def snapshot(folder: Path) -> dict:
    """sha256 of every file (hidden ones included) under ``folder``."""
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file() and not p.is_symlink()}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def refused(capsys, argv, *needles):
    code, out, err = run(capsys, *argv)
    assert code == 2, (argv, out, err)
    assert err.count("\n") == 1 and err.startswith("flexlv: error:"), err
    for n in needles:
        assert n in err, (n, err)
    return err


def folder_commands(tiny):
    """Every command that writes a folder, with cheap options (the tiny vehicle, FEM only)."""
    return {"reproduce": ["reproduce", "--vehicle", tiny, "--no-hinf"],
            "trajectory": ["trajectory", "--vehicle", tiny],
            "response": ["response", "--vehicle", tiny, "--methods", "fem"],
            "attitude": ["attitude", "--vehicle", tiny, "--method", "fem"]}


def file_commands(tiny):
    """Every command that writes single files: argv without the file, and the option taking it."""
    return {"bode": (["bode", "--vehicle", tiny, "--methods", "fem", "--n-freq", "50", "--no-hinf"], "--out"),
            "margins": (["margins", "--vehicle", tiny, "--method", "fem"], "--plot"),
            "plot": (["plot", "frequency-ratio", "--vehicle", tiny, "-n", "5"], "--out")}


def earlier_output(folder: Path, extra: dict | None = None):
    """A folder written by flexlv's own folder writer (what every folder command uses)."""
    with output_folder(folder, command="test") as f:
        (f / "report.md").write_text("earlier report")
        (f / "fig.png").write_bytes(b"\x89PNG earlier")
    for name, text in (extra or {}).items():
        (folder / name).write_text(text)


def user_folder(folder: Path, with_report_md: bool):
    folder.mkdir()
    (folder / "notes.txt").write_text("my notes")
    (folder / "thesis.tex").write_text("\\documentclass{article}")
    (folder / "data").mkdir()
    (folder / "data" / "meas.csv").write_text("t,y\n0,1\n")
    if with_report_md:
        (folder / "report.md").write_text("my own report")


@pytest.mark.parametrize("case", ["user files", "user files and a report.md", "earlier report plus an extra file",
                                  "earlier report with a changed file", "earlier report missing a file"])
def test_foreign_folders_are_refused_by_every_folder_command(tiny, tmp_path, capsys, case):
    d = tmp_path / "D"
    if case.startswith("user files"):
        user_folder(d, "report.md" in case)
        name = "data" if "report" not in case else "data"
    else:
        earlier_output(d, {"my_annotations.txt": "mine"} if "extra" in case else None)
        if "changed" in case:
            (d / "report.md").write_text("edited by the user")
        if "missing" in case:
            (d / "fig.png").unlink()
        name = {"earlier report plus an extra file": "my_annotations.txt",
                "earlier report with a changed file": "report.md", "earlier report missing a file": "fig.png"}[case]
    before = snapshot(d)
    for argv in folder_commands(tiny).values():
        refused(capsys, argv + ["--out", str(d)], name)
        assert snapshot(d) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["D"]  # no .partial folder


@pytest.mark.parametrize("where", [".", "", "cwd", "parent", "home", "root"])
def test_special_folders_are_always_refused_even_with_force(tiny, tmp_path, capsys, monkeypatch, where):
    work = tmp_path / "home" / "work"
    work.mkdir(parents=True)
    (work / "mine.txt").write_text("x")
    monkeypatch.chdir(work)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    target = {".": ".", "": "", "cwd": str(work), "parent": str(tmp_path), "home": str(tmp_path / "home"),
              "root": "/"}[where]
    why = {".": "current folder", "": "is empty", "cwd": "the current folder", "parent": "a parent of the current",
           "home": "your home folder", "root": "the filesystem root"}[where]
    before = snapshot(tmp_path)
    for argv in folder_commands(tiny).values():
        for force in ([], ["--force"]):
            refused(capsys, argv + ["--out", target] + force, why)
    assert snapshot(tmp_path) == before


def test_root_refused_when_it_is_not_a_parent(tmp_path, monkeypatch):
    from flexlv import FlexlvError
    from flexlv.io.output import check_out_dir
    monkeypatch.setattr(os, "getcwd", lambda: str(tmp_path))  # "/" is always a parent of a real cwd
    with pytest.raises(FlexlvError, match="the filesystem root"):
        check_out_dir("/", force=True)


def test_symlink_is_refused_and_its_target_kept(tiny, tmp_path, capsys):
    real = tmp_path / "real"
    earlier_output(real)
    link = tmp_path / "link"
    link.symlink_to(real)
    before = snapshot(real)
    for argv in folder_commands(tiny).values():
        refused(capsys, argv + ["--out", str(link), "--force"], "is a symbolic link")
    assert snapshot(real) == before and link.is_symlink()


def test_unwritable_places_are_refused(tiny, tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    for argv in folder_commands(tiny).values():
        refused(capsys, argv + ["--out", str(f)], "exists and is not a folder")
        refused(capsys, argv + ["--out", str(f / "sub")], "cannot write into")  # fails for root too
    assert f.read_text() == "x"


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores the permission bits; the file-as-parent case above "
                                              "is the read-only case that fails for root too")
def test_read_only_folder_is_refused(tiny, tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        for argv in folder_commands(tiny).values():
            refused(capsys, argv + ["--out", str(ro / "D")], "cannot write into")
    finally:
        ro.chmod(0o700)


def test_mount_point_refused_without_force_and_written_into_with_force(tiny, tmp_path, capsys, monkeypatch):
    d = tmp_path / "mnt"
    d.mkdir()
    (d / "keep.txt").write_text("user")
    import flexlv.io.output as out_mod
    monkeypatch.setattr(out_mod.os.path, "ismount", lambda p: Path(p) == d)
    refused(capsys, folder_commands(tiny)["trajectory"] + ["--out", str(d)], "is a mount point")
    code, _, err = run(capsys, *folder_commands(tiny)["trajectory"], "--out", str(d), "--force")
    assert code == 0, err
    assert (d / "keep.txt").read_text() == "user" and (d / "trajectory.csv").is_file()
    assert not [p for p in d.iterdir() if ".partial-" in p.name]


def test_new_then_own_folder_is_replaced_with_umask_modes(tiny, tmp_path, capsys):
    d = tmp_path / "rep"
    old = os.umask(0o022)
    try:
        assert run(capsys, *folder_commands(tiny)["reproduce"], "--out", str(d))[0] == 0
        assert (d / "report.md").is_file() and (d / MANIFEST).is_file()
        assert oct(d.stat().st_mode & 0o777) == "0o755" and oct((d / "report.md").stat().st_mode & 0o777) == "0o644"
        earlier = snapshot(d)
        assert run(capsys, *folder_commands(tiny)["reproduce"], "--out", str(d))[0] == 0  # own folder: replaced
        assert set(snapshot(d)) == set(earlier)
    finally:
        os.umask(old)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]


def test_force_writes_into_a_user_folder_without_touching_other_files(tiny, tmp_path, capsys):
    d = tmp_path / "D"
    user_folder(d, with_report_md=True)
    before = snapshot(d)
    code, _, err = run(capsys, *folder_commands(tiny)["trajectory"], "--out", str(d), "--force")
    assert code == 0, err
    after = snapshot(d)
    assert {k: after[k] for k in before} == before  # every user file byte-identical
    assert {"trajectory.csv", "fig7_pitch.png", MANIFEST} <= set(after)
    refused(capsys, folder_commands(tiny)["trajectory"] + ["--out", str(d)], "which flexlv did not write")


@pytest.mark.parametrize("cmd", ["bode", "margins", "plot"])
def test_single_files_never_overwritten_silently(tiny, tmp_path, capsys, cmd):
    argv, opt = file_commands(tiny)[cmd]
    user = tmp_path / "measured.png"
    user.write_bytes(b"user figure")
    refused(capsys, argv + [opt, str(user)], "exists and was not written by flexlv", "--force")
    refused(capsys, argv + [opt, str(tmp_path / "fig.txt")], "ending in .png")
    refused(capsys, argv + [opt, str(tmp_path)], "is a folder")
    refused(capsys, argv + [opt, ""], "is empty")
    assert user.read_bytes() == b"user figure" and sorted(p.name for p in tmp_path.iterdir()) == ["measured.png"]
    new = tmp_path / "new.png"
    assert run(capsys, *argv, opt, str(new))[0] in (0, 1)
    assert new.read_bytes()[:4] == b"\x89PNG"
    assert run(capsys, *argv, opt, str(new))[0] in (0, 1)  # flexlv's own, unchanged file: rewritten
    new.write_bytes(b"edited")
    refused(capsys, argv + [opt, str(new)], "exists and was not written by flexlv")
    assert run(capsys, *argv, opt, str(new), "--force")[0] in (0, 1)
    assert new.read_bytes()[:4] == b"\x89PNG"
    assert not [p for p in tmp_path.iterdir() if ".partial-" in p.name]


def test_bode_csv_beside_the_png_is_protected(tiny, tmp_path, capsys):
    argv, _ = file_commands(tiny)["bode"]
    (tmp_path / "measured.csv").write_text("my measurements")
    refused(capsys, argv + ["--out", str(tmp_path / "measured.png")], "measured.csv", "exists")
    assert (tmp_path / "measured.csv").read_text() == "my measurements"
    assert not (tmp_path / "measured.png").exists()
