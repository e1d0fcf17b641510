# SPDX-License-Identifier: GPL-3.0-or-later
"""Output folders and files: where things go, written whole or not at all, and OS errors as sentences.

Every file Textury writes goes through :func:`atomic_write`: it is written under a temporary name in its
own folder and renamed into place, so an interrupted run never leaves half a file, and it gets the
permissions any new file gets (0644 under the usual umask 022), not the temporary file's private 0600.
Every folder goes through :func:`output_folder` and :func:`ensure_folder`. Any :class:`OSError` on the way
becomes a :class:`TexturyError` that names the path and says what is wrong (:func:`explain`).
"""

import errno
import os
import re
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

from ..errors import TexturyError

__all__ = ["explain", "output_folder", "ensure_folder", "check_targets", "atomic_write", "discard_abandoned_writes",
           "staging", "discard_staging", "discard_abandoned_staging", "publish", "safe_name"]


def _read_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


# What a newly created file's mode would be, read once (reading it means setting it for an instant).
NEW_FILE_MODE = 0o666 & ~_read_umask()

_REASONS = {
    errno.EACCES: "permission denied",
    errno.EPERM: "permission denied",
    errno.EROFS: "the disk is read-only",
    errno.ENOSPC: "the disk is full",
    errno.EDQUOT: "the disk quota is used up",
    errno.ENOTDIR: "a file stands where a folder is needed",
    errno.EISDIR: "a folder of that name is in the way",
    errno.EEXIST: "a file of that name is in the way",
    errno.ENAMETOOLONG: "the name is too long",
    errno.ENOENT: "it does not exist",
}


def explain(error: OSError, path) -> TexturyError:
    """The error for people: ``"Could not write '<path>': the disk is full"``."""
    reason = _REASONS.get(error.errno, error.strerror or str(error))
    return TexturyError(f"Could not write '{path}': {reason}")


def output_folder(text: str, blend_folder: str | None) -> Path:
    """The folder a user typed, resolved: ``//`` is the .blend file's folder (``blend_folder``; None while
    the file is unsaved, when such a path has nowhere safe to go), ``~`` the home folder; an empty text is
    refused. Nothing is created here (see :func:`ensure_folder`)."""
    text = (text or "").strip()
    if not text:
        raise TexturyError("Choose an output folder: the folder is empty")
    if text.startswith("//"):
        if blend_folder is None:
            raise TexturyError(
                f"'{text}' is relative to the .blend file, which is not saved yet: save the file first, or "
                "choose an absolute output folder (Blender deletes its temporary folder when it quits)")
        return Path(blend_folder) / text[2:]
    return Path(os.path.expanduser(text))


def ensure_folder(folder) -> Path:
    """Create ``folder`` (and its parents) if needed and check that files can be written in it: ``returns``
    it, or raises :class:`TexturyError` naming what is in the way."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise TexturyError(f"Could not use '{folder}' as a folder: a file of that name is in the way") from None
    except OSError as error:
        raise explain(error, folder) from None
    if not folder.is_dir():
        raise TexturyError(f"Could not use '{folder}' as a folder: a file of that name is in the way")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise TexturyError(f"Could not write in '{folder}': permission denied")
    return folder


def check_targets(paths) -> None:
    """Raise :class:`TexturyError` before anything is written when a file of ``paths`` cannot be made: its
    folder cannot be used, or a folder of its name is in the way."""
    for folder in sorted({Path(path).parent for path in paths}):
        ensure_folder(folder)
    for path in paths:
        if Path(path).is_dir():
            raise TexturyError(f"Could not write '{path}': a folder of that name is in the way")


@contextmanager
def atomic_write(path):
    """``with atomic_write(path) as temporary: ...write temporary...``: on success the temporary file
    replaces ``path`` (with :data:`NEW_FILE_MODE`); on any error it is removed and ``path`` is untouched.
    An empty result is an error too. OS errors become :class:`TexturyError`."""
    path = Path(path)
    check_targets([path])
    temporary = None
    try:
        handle, temporary = tempfile.mkstemp(prefix=_temporary_prefix(path), suffix=path.suffix, dir=path.parent)
        os.close(handle)
    except OSError as error:
        raise explain(error, path) from None
    except BaseException:  # Ctrl-C between making the file and closing it: the file goes too
        if temporary is not None and os.path.exists(temporary):
            os.remove(temporary)
        raise
    try:
        yield temporary
        if os.path.getsize(temporary) == 0:
            raise TexturyError(f"Nothing was written for '{path}'")
        os.chmod(temporary, NEW_FILE_MODE)
        os.replace(temporary, path)
    except OSError as error:
        raise explain(error, path) from None
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)


def _temporary_prefix(path: Path) -> str:
    return f".{path.stem}-"


def discard_abandoned_writes(path) -> list:
    """Remove the temporary files that :func:`atomic_write` of ``path`` left when its process was killed
    outright in the middle of writing (call it only where nothing is writing ``path`` now): ``returns``
    them."""
    path = Path(path)
    removed = []
    for temporary in path.parent.glob(f"{_temporary_prefix(path)}*{path.suffix}"):
        if temporary.is_file() and len(temporary.name) == len(_temporary_prefix(path)) + 8 + len(path.suffix):
            temporary.unlink(missing_ok=True)
            removed.append(temporary)
    return removed


# The folders where this process makes its jobs' private folders (see :func:`staging`,
# :func:`discard_staging`); the private folders carry the process's id in their names.
_STAGING_PARENTS = set()


@contextmanager
def staging(folder, name: str):
    """``with staging(out, name) as stage:`` a private folder inside ``out`` (created) where one job's files
    are made; it is removed on the way out, with whatever :func:`publish` did not move out of it."""
    folder = ensure_folder(folder)
    _STAGING_PARENTS.add(folder)
    try:
        stage = Path(tempfile.mkdtemp(prefix=f"{_staging_prefix()}{name[:40]}-", dir=folder))
    except OSError as error:
        raise explain(error, folder) from None
    try:
        yield stage
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def _staging_prefix() -> str:
    return f".textury-{os.getpid()}-"


def discard_staging() -> None:
    """Remove every private folder this process left behind: Ctrl-C can land while one is being made or
    removed."""
    for parent in _STAGING_PARENTS:
        for stage in Path(parent).glob(f"{_staging_prefix()}*"):
            shutil.rmtree(stage, ignore_errors=True)


def discard_abandoned_staging(folder) -> list:
    """Remove the private folders that runs killed outright (no Ctrl-C: a SIGKILL, a crash, a power cut)
    left in ``folder``: those of processes that no longer exist on this machine. ``returns`` them."""
    removed = []
    for stage in Path(folder).glob(".textury-*-*"):
        try:
            pid = int(stage.name.split("-")[1])
        except (IndexError, ValueError):
            continue
        if pid != os.getpid() and not _alive(pid) and stage.is_dir():
            shutil.rmtree(stage, ignore_errors=True)
            removed.append(stage)
    return removed


def _alive(pid: int) -> bool:
    if os.name != "posix":
        return True  # no cheap check: leave it
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def publish(stage, made, folder) -> list:
    """Move the files ``made`` (paths inside ``stage``) into ``folder``, each replacing any file of its
    name: ``returns`` their new paths. Called once every file of a job is done."""
    targets = [Path(folder) / Path(path).relative_to(stage) for path in made]
    check_targets(targets)  # everything checked before anything moves
    moved = []
    for path, target in zip(made, targets, strict=True):
        try:
            os.replace(path, target)
        except OSError as error:
            raise explain(error, target) from None
        moved.append(target)
    return moved


_UNSAFE = re.compile(r"[^A-Za-z0-9_-]")
MAX_NAME = 96


def safe_name(text: str, fallback: str = "asset") -> str:
    """``text`` as a file-name part that is safe everywhere: every character but ASCII letters, digits,
    ``_`` and ``-`` becomes ``_`` (so no ``/``, ``..``, space or non-ASCII letter survives), no leading
    ``-`` (a name never reads as a command's option), at most :data:`MAX_NAME` characters, never empty."""
    name = _UNSAFE.sub("_", str(text)).lstrip("-")[:MAX_NAME]
    return name if name.strip("_") else fallback
