"""Output folders and files that cannot hurt the user's files.

Rules (the command line's ``--help`` and the README state the same):

Folders (``reproduce``, ``trajectory``, ``response``, ``attitude`` ``--out``)
    * A folder is *flexlv's own* when it holds a manifest
      (:data:`MANIFEST`: tool, version, command and the sha256 of every file)
      that still matches its content exactly: no extra file, folder or link,
      no changed or missing file.  An empty folder counts as own.
    * A new output is built in a hidden ``.NAME.partial-*`` folder beside the
      target, then swapped in (old folder renamed aside, new one renamed in,
      old one deleted), with SIGINT/SIGTERM held during the swap.  A failure
      or an interrupt at any point leaves the earlier output intact and no
      ``.partial`` folder behind.  Folder modes follow the umask.
    * Only an own folder is replaced.  Anything else is refused, naming the
      first file that flexlv did not write.
    * ``--force`` on a folder that is not flexlv's own (or on a mount point,
      which cannot be renamed): flexlv writes its files *into* the folder,
      each one replaced atomically, overwriting files of the same names and
      never deleting or changing any other file.  The manifest then lists
      flexlv's files only, so the folder is still not "own" afterwards.
    * Always refused, even with ``--force``: ``""``, ``.``, the current
      folder, any parent of it, the home folder, the filesystem root, a
      symbolic link (give the real path) and an existing non-folder.

Single files (``bode --out`` PNG and its CSV, ``margins --plot``, ``plot --out``)
    * The name must end in ``.png`` (the CSV of ``bode`` takes the PNG's name
      with ``.csv``); a folder is refused.
    * An existing file is overwritten only if the manifest in its folder
      records it with the same sha256 (flexlv wrote it and nobody changed
      it), or with ``--force``.  Each file is written to a temporary name and
      renamed into place, then recorded in that manifest.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import tempfile
from pathlib import Path

from ..errors import FlexlvError
from .interrupt import deferred_signals, raise_if_interrupted

__all__ = ["MANIFEST", "check_out_dir", "check_out_file", "output_folder", "write_figure", "write_text_file",
           "folder_is_own"]

#: Name of the manifest written into every output folder (and beside single files).
MANIFEST = ".flexlv-manifest.json"

_FORCE_HINT = "choose an empty or new folder, or add --force to write flexlv's files into it and leave the others"


def _test_hook(name: str) -> None:
    """Called at fixed points of the swap; tests replace it to interrupt there."""


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _dir_mode() -> int:
    old = os.umask(0)
    os.umask(old)
    return 0o777 & ~old


def _file_mode() -> int:
    return _dir_mode() & 0o666


def _read_manifest(folder: Path) -> dict | None:
    """The manifest of ``folder`` as a dict, None if absent; a FlexlvError if unreadable."""
    p = folder / MANIFEST
    if not p.is_file() or p.is_symlink():
        return None
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return {"tool": None, "files": {}}
    if not isinstance(data, dict) or not isinstance(data.get("files"), dict):
        return {"tool": None, "files": {}}
    return data


def _manifest_text(files: dict, command: str) -> str:
    from .. import __version__
    return json.dumps({"tool": "flexlv", "version": __version__, "command": command,
                       "files": dict(sorted(files.items()))}, indent=2) + "\n"


def _contents(folder: Path):
    """Relative paths of everything in ``folder``: (files, others) where others are folders and links."""
    files, others = [], []
    for root, dirs, names in os.walk(folder):
        r = Path(root)
        for d in dirs:
            others.append((r / d).relative_to(folder).as_posix())
        for n in names:
            p = r / n
            (others if p.is_symlink() else files).append(p.relative_to(folder).as_posix())
    return sorted(files), sorted(others)


def folder_is_own(folder: Path, option: str = "--out") -> str | None:
    """Tell whether a folder is flexlv's own: empty, or matching its flexlv manifest exactly.

    Parameters
    ----------
    folder : pathlib.Path
        An existing folder.
    option : str
        Command-line option named at the start of the reason (e.g. ``--out``).

    Returns
    -------
    str or None
        None if the folder is own; otherwise one sentence naming the first
        file, folder or link that flexlv did not write (or that was changed
        or removed since).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     empty = folder_is_own(Path(d))
    ...     _ = (Path(d) / "notes.txt").write_text("mine")
    ...     print(empty, "|", folder_is_own(Path(d)).replace(d, "D"))
    None | --out D holds notes.txt, which flexlv did not write (no flexlv manifest)
    """
    files, others = _contents(folder)
    if not files and not others:
        return None
    man = _read_manifest(folder)
    foreign = [f for f in files if f != MANIFEST]
    if man is None:
        first = (others + foreign)[0] if (others or foreign) else MANIFEST
        return f"{option} {folder} holds {first}, which flexlv did not write (no flexlv manifest)"
    if man.get("tool") != "flexlv":
        return f"{option} {folder} holds {MANIFEST}, which is not a valid flexlv manifest"
    listed = man["files"]
    for o in others:  # a link, or a folder that holds none of flexlv's files
        if (folder / o).is_symlink() or not any(f.startswith(o + "/") for f in listed):
            return f"{option} {folder} holds {o}, which flexlv did not write"
    for f in foreign:
        if f not in listed:
            return f"{option} {folder} holds {f}, which flexlv did not write"
    for f, digest in listed.items():
        p = folder / f
        if not p.is_file() or p.is_symlink():
            return f"{option} {folder} no longer holds {f}, which flexlv wrote (the folder was changed)"
        if _sha256(p) != digest:
            return f"{option} {folder} holds {f}, changed since flexlv wrote it"
    return None


def _refuse_special(path: str | os.PathLike, option: str) -> Path:
    """The checks that ``--force`` never lifts; returns the absolute (unresolved) path."""
    text = os.fspath(path)
    if not text.strip():
        raise FlexlvError(f"{option} is empty; give a new folder name such as flexlv-out")
    if Path(text) == Path("."):
        raise FlexlvError(f"{option} {text!r} is the current folder, which flexlv never replaces or fills; "
                          f"give a new folder name")
    target = Path(os.path.abspath(text))
    cwd = Path(os.getcwd())
    home = Path.home()
    for p in {target, Path(os.path.realpath(target))}:
        if p == Path(p.anchor):
            why = "the filesystem root"
        elif p in (home, Path(os.path.realpath(home))):
            why = "your home folder"
        elif p == cwd:
            why = "the current folder"
        elif p in cwd.parents:
            why = "a parent of the current folder"
        else:
            continue
        raise FlexlvError(f"{option} {text} is {why}, which flexlv never replaces or fills; give a new folder name")
    return target


def check_out_dir(path, option: str = "--out", force: bool = False) -> Path:
    """Refuse an output folder that flexlv may not replace (see the module docstring); return its absolute path.

    Parameters
    ----------
    path : str or os.PathLike
        The requested output folder (need not exist).
    option : str
        Command-line option named in the error messages.
    force : bool
        Accept an existing folder that is not flexlv's own (its files are
        then written into it); the special folders are refused all the same.

    Returns
    -------
    pathlib.Path
        The absolute, unresolved path of the folder.

    Raises
    ------
    FlexlvError
        With the reason and the offending file named: an empty path, the
        current folder, a parent of it, the home folder, the root, a
        symbolic link, an existing non-folder, a mount point or a folder
        that is not flexlv's own (both without ``force``), or a parent that
        is a file.

    Examples
    --------
    >>> check_out_dir(".", force=True)
    Traceback (most recent call last):
    ...
    flexlv.errors.FlexlvError: --out '.' is the current folder, which flexlv never replaces or fills; give a new folder name
    """
    target = _refuse_special(path, option)
    if target.is_symlink():
        raise FlexlvError(f"{option} {path} is a symbolic link (to {os.readlink(target)}); flexlv does not write "
                          f"through links: give the real folder path or a new folder")
    if target.exists() and not target.is_dir():
        raise FlexlvError(f"{option} {path} exists and is not a folder; choose another {option}")
    if target.is_dir() and not force:
        if os.path.ismount(target):
            raise FlexlvError(f"{option} {path} is a mount point, which cannot be replaced by renaming; choose a "
                              f"new folder inside it, or add --force to write flexlv's files into it")
        why = folder_is_own(target, option)
        if why:
            raise FlexlvError(f"{why}; {_FORCE_HINT}")
    for p in [target.parent, *target.parent.parents]:
        if p.exists():
            if not p.is_dir():
                raise FlexlvError(f"cannot write into {target.parent}: {p} is not a folder; choose a writable "
                                  f"{option}")
            break
    return target


@contextlib.contextmanager
def output_folder(path, option: str = "--out", force: bool = False, command: str = ""):
    """Build an output folder safely: a context manager yielding the staging folder to write into.

    On a normal exit the manifest is written and the folder swapped in
    (or, with ``force`` on a foreign folder, the files moved into it); on an
    exception or interrupt the staging folder is removed and the target is
    untouched.

    Parameters
    ----------
    path : str or os.PathLike
        The output folder, checked by :func:`check_out_dir`.
    option : str
        Command-line option named in the error messages.
    force : bool
        Write into an existing folder that is not flexlv's own (see the
        module docstring).
    command : str
        The command line recorded in the manifest.

    Yields
    ------
    pathlib.Path
        A hidden ``.NAME.partial-*`` staging folder (empty) to write the
        output files into.

    Raises
    ------
    FlexlvError
        If :func:`check_out_dir` refuses the folder, the folder cannot be
        created, or the target stopped being flexlv's own while the output
        was built.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     with output_folder(Path(d) / "out", command="flexlv demo") as stage:
    ...         _ = (stage / "a.csv").write_text("x,1")
    ...     print(sorted(p.name for p in (Path(d) / "out").iterdir()), folder_is_own(Path(d) / "out"))
    ['.flexlv-manifest.json', 'a.csv'] None
    """
    target = check_out_dir(path, option, force)
    in_place = force and target.is_dir() and (os.path.ismount(target) or folder_is_own(target, option) is not None)
    base = target if in_place else target.parent
    try:
        base.mkdir(parents=True, exist_ok=True, mode=_dir_mode())
        staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.partial-", dir=base))
        os.chmod(staging, _dir_mode())  # mkdtemp makes 0700
    except OSError as exc:
        raise FlexlvError(f"cannot write into {base}: {exc.strerror or exc}; choose a writable {option}") from None
    committed = False
    try:
        yield staging
        with deferred_signals() as pending:
            _test_hook("before_swap")
            if not pending():
                (_move_in if in_place else _swap)(staging, target, option, command)
                committed = True
        # a signal held above is raised here, with the target untouched or fully swapped
        raise_if_interrupted()
    finally:
        if not committed:
            with deferred_signals():
                shutil.rmtree(staging, ignore_errors=True)


def _swap(staging: Path, target: Path, option: str, command: str) -> None:
    files, _ = _contents(staging)
    (staging / MANIFEST).write_text(_manifest_text({f: _sha256(staging / f) for f in files}, command))
    os.chmod(staging / MANIFEST, _file_mode())
    if not target.exists():
        os.rename(staging, target)
        return
    why = folder_is_own(target, option)  # again: the user may have added a file while we computed
    if why:
        raise FlexlvError(f"{why} (while flexlv was running); nothing was replaced: {_FORCE_HINT}")
    aside = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=target.parent))
    os.rename(target, aside / "old")
    _test_hook("between_renames")
    try:
        os.rename(staging, target)
    except BaseException:
        os.rename(aside / "old", target)
        shutil.rmtree(aside, ignore_errors=True)
        raise
    shutil.rmtree(aside)


def _move_in(staging: Path, target: Path, option: str, command: str) -> None:
    files, others = _contents(staging)
    if others:  # pragma: no cover - the commands write flat folders
        raise FlexlvError(f"internal: {option} output holds a sub-folder {others[0]}")
    for f in files:
        if (target / f).is_dir() and not (target / f).is_symlink():
            raise FlexlvError(f"{option} {target} holds a folder {f} where flexlv writes a file; rename it")
    old = _read_manifest(target) or {"files": {}}
    keep = {f: d for f, d in old["files"].items() if (target / f).is_file() and f not in files
            and _sha256(target / f) == d} if old.get("tool") == "flexlv" else {}
    digests = {f: _sha256(staging / f) for f in files}
    for f in files:
        os.replace(staging / f, target / f)
    _write_manifest_atomic(target, {**keep, **digests}, command)
    shutil.rmtree(staging, ignore_errors=True)


def _write_manifest_atomic(folder: Path, files: dict, command: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=".flexlv-manifest.partial-", dir=folder)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(_manifest_text(files, command))
        os.chmod(tmp, _file_mode())
        os.replace(tmp, folder / MANIFEST)
    except BaseException:
        with deferred_signals():
            Path(tmp).unlink(missing_ok=True)
        raise


# -------------------------------------------------------------- single files
def check_out_file(path, option: str = "--out", force: bool = False, suffix: str = ".png",
                   what: str = "the figure") -> Path:
    """Refuse a single-file output that flexlv may not write (see the module docstring); return the path.

    Parameters
    ----------
    path : str or os.PathLike
        The requested output file.
    option : str
        Command-line option named in the error messages.
    force : bool
        Overwrite an existing file that flexlv did not write (or that was
        changed since).
    suffix : str
        Required file-name ending, lower case with the dot (compared
        case-insensitively).
    what : str
        What the file holds, for the error message (e.g. ``"the figure"``).

    Returns
    -------
    pathlib.Path
        ``path`` as given (not made absolute).

    Raises
    ------
    FlexlvError
        If the path is empty, a folder, does not end in ``suffix``, exists
        and is not recorded in the manifest beside it (without ``force``), or
        a parent is a file.

    Examples
    --------
    >>> check_out_file("bode.txt")
    Traceback (most recent call last):
    ...
    flexlv.errors.FlexlvError: --out bode.txt: flexlv writes the figure as PNG; give a file name ending in .png
    """
    text = os.fspath(path)
    if not text.strip():
        raise FlexlvError(f"{option} is empty; give a file name ending in {suffix}")
    p = Path(text)
    if p.is_dir():
        raise FlexlvError(f"{option} {text} is a folder; give a file name ending in {suffix}, "
                          f"e.g. {p / ('figure' + suffix)}")
    if p.suffix.lower() != suffix:
        raise FlexlvError(f"{option} {text}: flexlv writes {what} as {suffix[1:].upper()}; give a file name "
                          f"ending in {suffix}")
    if (p.exists() or p.is_symlink()) and not force and not _recorded(p):
        raise FlexlvError(f"{option} {text} exists and was not written by flexlv (or was changed since); choose "
                          f"another name, or add --force to overwrite it")
    for q in [p.absolute().parent, *p.absolute().parent.parents]:
        if q.exists():
            if not q.is_dir():
                raise FlexlvError(f"cannot write {text}: {q} is not a folder; choose a writable {option}")
            break
    return p


def _recorded(p: Path) -> bool:
    if p.is_symlink() or not p.is_file():
        return False
    man = _read_manifest(p.parent)
    return bool(man and man.get("tool") == "flexlv" and man["files"].get(p.name) == _sha256(p))


def _write_atomic(p: Path, write, command: str) -> Path:
    folder = p.absolute().parent
    try:
        folder.mkdir(parents=True, exist_ok=True, mode=_dir_mode())
        fd, tmp = tempfile.mkstemp(prefix=f".{p.stem}.partial-", suffix=p.suffix, dir=folder)
        os.close(fd)
    except OSError as exc:
        raise FlexlvError(f"cannot write {p}: {exc.strerror or exc}; choose a writable folder") from None
    try:
        write(Path(tmp))
        os.chmod(tmp, _file_mode())
        os.replace(tmp, p)
    except BaseException:
        with deferred_signals():
            Path(tmp).unlink(missing_ok=True)
        raise
    man = _read_manifest(folder)
    files = dict(man["files"]) if man and man.get("tool") == "flexlv" else {}
    files[p.name] = _sha256(p)
    _write_manifest_atomic(folder, files, command or (man or {}).get("command", ""))
    return p


def write_figure(fig, path, command: str = "") -> Path:
    """Save a matplotlib figure as PNG to ``path`` atomically and record it in the manifest beside it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (saved by :func:`flexlv.plots.save`).
    path : str or os.PathLike
        Target file; its folder is created if needed.  Not checked here:
        call :func:`check_out_file` first.
    command : str
        The command line recorded in the manifest (empty: keep the
        manifest's previous command).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    FlexlvError
        If the folder or the temporary file cannot be created.
    """
    from .. import plots
    return _write_atomic(Path(path), lambda tmp: plots.save(fig, tmp), command)


def write_text_file(path, text: str, command: str = "") -> Path:
    """Write ``text`` to ``path`` atomically and record it in the manifest beside it.

    Parameters
    ----------
    path : str or os.PathLike
        Target file; its folder is created if needed.  Not checked here:
        call :func:`check_out_file` first.
    text : str
        File content (written with the locale's default encoding).
    command : str
        The command line recorded in the manifest (empty: keep the
        manifest's previous command).

    Returns
    -------
    pathlib.Path
        ``path`` as a Path.

    Raises
    ------
    FlexlvError
        If the folder or the temporary file cannot be created.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = write_text_file(Path(d) / "table.csv", "mode,f_hz")
    ...     print(p.read_text(), folder_is_own(Path(d)))
    mode,f_hz None
    """
    return _write_atomic(Path(path), lambda tmp: tmp.write_text(text), command)
