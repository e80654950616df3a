"""Writing output files whole or not at all, and JSON-ready values.

Every file nailkit writes goes through a temporary sibling in the same folder that replaces
the target with ``os.replace`` only once it is complete; a set of files (a design export, a
sweep) is written into a staging folder beside its target that then takes the target's place
(:func:`staged_folder`). So an error, SIGINT or SIGTERM leaves no partial file or set (and an
earlier one untouched), and what a run killed outright leaves behind is cleaned up by the next
write to the same place.
"""

from __future__ import annotations

import contextlib
import glob
import math
import os
import re
import shutil
import stat
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path

from nailkit.errors import InputFileError
from nailkit.interrupts import Interrupted, deferred, note_written


_KINDS = ((stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO"),
          (stat.S_ISSOCK, "a socket"))


def _kind(mode: int) -> str:
    """What a file of ``mode`` is that is neither a regular file nor a folder ("a character device")."""
    return next((name for test, name in _KINDS if test(mode)), "a special file")


def check_folder(path: str | Path) -> Path:
    """``path`` as a Path for a file to write; raises :class:`InputFileError` if its folder does not
    exist, or the path exists and is not a regular file (a folder, a device, a FIFO, a socket: writing
    would replace it by a file), or the OS refuses to look (call it before long computations)."""
    path = Path(path)
    try:
        if not stat.S_ISDIR(path.parent.stat().st_mode):
            raise InputFileError(f"{path}: {path.parent} is not a folder")
        mode = path.stat().st_mode  # follows links: a link to /dev/null names the device
    except FileNotFoundError:
        if not path.parent.is_dir():
            raise InputFileError(f"{path}: folder {path.parent} does not exist") from None
        return path
    except OSError as exc:  # permission denied on the way, a symlink loop
        raise InputFileError(f"{path}: cannot write: {exc.strerror or exc}") from None
    if stat.S_ISDIR(mode):
        raise InputFileError(f"{path}: is a folder, expected a file name")
    if not stat.S_ISREG(mode):
        raise InputFileError(f"{path}: exists and is {_kind(mode)}, not a regular file; name a file to write")
    return path


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_TEMP_FILE = re.compile(r"^\.(?P<name>.+)\.(?P<pid>[0-9]+)\.[^.]+\.tmp(?P<suffix>(\.[^.]*)?)$")
"""A temporary file of :func:`atomic_path`: ``.<name>.<pid>.<random>.tmp<suffix>``."""


def sweep_stale_files(folder: str | Path, name: str | None = None) -> None:
    """Delete the temporary files (of ``name`` only, if given) that runs killed outright left in ``folder``.

    Only a file whose writing process no longer runs is deleted (another run may be writing the rest)."""
    folder = Path(folder)
    pattern = ".*.tmp*" if name is None else f".{glob.escape(name)}.*.tmp*"
    for tmp in folder.glob(pattern):
        match = _TEMP_FILE.match(tmp.name)
        if match is None or (name is not None and match["name"] != name) or _alive(int(match["pid"])):
            continue
        if tmp.is_file() and not tmp.is_symlink():
            tmp.unlink(missing_ok=True)


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path next to ``path`` (same suffix); on success it replaces ``path``.

    On an exception the temporary file is removed and ``path`` is left as it was. The file
    gets ordinary permissions (0666 less the umask), not mkstemp's 0600.
    """
    path = check_folder(path)
    sweep_stale_files(path.parent, path.name)
    try:
        handle, tmp_name = tempfile.mkstemp(
            prefix=f".{path.name}.{os.getpid()}.", suffix=f".tmp{path.suffix}", dir=path.parent
        )
    except OSError as exc:
        raise InputFileError(f"{path}: cannot write: {exc.strerror or exc}") from None
    os.close(handle)
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except OSError as exc:
        raise InputFileError(f"{path}: cannot write: {exc.strerror or exc}") from None
    finally:
        tmp.unlink(missing_ok=True)


def atomic_write(path: str | Path, data: bytes | str) -> None:
    """Write ``data`` (bytes, or text as UTF-8) to ``path`` atomically, flushed to disk."""
    payload = data.encode() if isinstance(data, str) else data
    with atomic_path(path) as tmp, open(tmp, "wb") as handle:
        handle.write(payload)
        handle.flush()
        os.fsync(handle.fileno())


STAGE_TAG = ".nailkit-stage-"
"""Middle part of a staging folder's name: ``.<target>.nailkit-stage-<pid>-<random>``."""
BACKUP_TAG = ".nailkit-old-"
"""Middle part of the name the previous folder has during a swap: ``.<target>.nailkit-old-<pid>-<random>``."""


def _alive(pid: int) -> bool:
    """Whether process ``pid`` still runs (its staging folders may be in use)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # another user's process
        return True
    return True


def _owner_pid(name: str, tag: str) -> int | None:
    """The pid in a staging or backup folder name, None if the name is not one."""
    pid, _, rest = name.partition(tag)[2].partition("-")
    return int(pid) if pid.isdigit() and rest else None


def sweep_stale(out_dir: Path) -> None:
    """Clean up after runs that were killed while writing ``out_dir``.

    A backup of a killed swap whose target is missing is the complete earlier set and is put
    back; other backups and staging folders of processes that no longer run are deleted.
    """
    parent = out_dir.parent
    if not parent.is_dir():
        return
    for tag in (BACKUP_TAG, STAGE_TAG):
        for folder in sorted(parent.glob(f".{glob.escape(out_dir.name)}{tag}*")):
            pid = _owner_pid(folder.name[len(out_dir.name) + 1:], tag)
            if pid is None or _alive(pid) or not folder.is_dir():
                continue
            if tag == BACKUP_TAG and not out_dir.exists():
                os.rename(folder, out_dir)
            else:
                shutil.rmtree(folder, ignore_errors=True)


def _target(out_dir: str | Path) -> Path:
    """The folder a set of files is committed to; refuses targets that cannot be swapped."""
    if str(out_dir).strip() == "":
        raise InputFileError("output folder: empty name (it would be the current folder)")
    out_dir = Path(os.path.abspath(out_dir))
    try:
        return _swappable(out_dir)
    except OSError as exc:  # permission denied on the way (Path.exists lets EACCES out), a symlink loop
        raise InputFileError(f"{out_dir}: cannot write: {exc.strerror or exc}") from None


def _swappable(out_dir: Path) -> Path:
    if out_dir.is_symlink():
        out_dir = out_dir.resolve()  # swap the folder the link points to; the link stays
    if out_dir.exists() and not out_dir.is_dir():
        raise InputFileError(f"{out_dir}: exists and is not a folder")
    if not out_dir.exists():
        return out_dir
    cwd = Path.cwd().resolve()
    if out_dir.resolve() == cwd or out_dir.resolve() in cwd.parents:
        raise InputFileError(f"{out_dir}: is the current folder or holds it; an output folder is replaced as a whole, "
                             "name a folder of its own")
    if os.path.ismount(out_dir):
        raise InputFileError(
            f"{out_dir}: is a mount point; an output folder is replaced as a whole, name a folder inside it"
        )
    mode = out_dir.stat().st_mode
    if not (mode & stat.S_IWUSR and os.access(out_dir, os.W_OK)):  # root may write anyway: the mode says no
        raise InputFileError(f"{out_dir}: is read-only (mode {stat.S_IMODE(mode):04o}); make it writable or name "
                             "another output folder")
    return out_dir


def _carry_over(out_dir: Path, stage: Path, replaces: Iterable[str]) -> None:
    """Link into ``stage`` every entry of ``out_dir`` that the new set neither holds nor replaces."""
    new, dropped = {p.name for p in stage.iterdir()}, set(replaces)
    for entry in out_dir.iterdir():
        if entry.name in dropped:
            continue
        if entry.name in new:
            mode = entry.lstat().st_mode
            if stat.S_ISDIR(mode):
                raise InputFileError(f"{entry}: is a folder, expected a file name")
            if not (stat.S_ISREG(mode) or stat.S_ISLNK(mode)):
                raise InputFileError(f"{entry}: exists and is {_kind(mode)}, not a regular file; name a file to write")
            continue
        if entry.is_symlink():
            os.symlink(os.readlink(entry), stage / entry.name)
        elif entry.is_dir():
            shutil.copytree(entry, stage / entry.name, symlinks=True, copy_function=_link_or_copy)
        else:
            _link_or_copy(entry, stage / entry.name)


def _link_or_copy(src, dst) -> None:
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


@contextlib.contextmanager
def staged_folder(out_dir: str | Path, *, replaces: Iterable[str] = ()) -> Iterator[Path]:
    """Yield an empty folder in which to write the whole set of files meant for ``out_dir``.

    When the block succeeds the folder takes the place of ``out_dir`` (parents created as
    needed) in one swap of renames: the new set replaces same-named files and the names in
    ``replaces`` (an earlier set's files), other entries are kept (hard-linked across). When
    it raises, ``out_dir`` is left as it was and the folders this call created are removed.
    SIGINT and SIGTERM wait for the swap and the deletion of the set it replaced
    (:func:`nailkit.interrupts.deferred`); after a run
    killed outright, the next call puts the earlier set back or deletes the stale staging
    folder (:func:`sweep_stale`). Write failures raise :class:`InputFileError`.
    """
    out_dir = _target(out_dir)
    created = [p for p in (out_dir, *out_dir.parents) if not p.exists()][::-1]  # outermost first
    stage, committed = None, False
    try:
        sweep_stale(out_dir)
        out_dir.parent.mkdir(parents=True, exist_ok=True)
        with deferred():  # a signal waits until the new staging folder is named, so that it is removed below
            stage = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}{STAGE_TAG}{os.getpid()}-", dir=out_dir.parent))
        yield stage
        if out_dir.is_dir():
            _carry_over(out_dir, stage, replaces)
            shutil.copymode(out_dir, stage)
        else:
            os.chmod(stage, 0o777 & ~_umask())
        backup = stage.with_name(stage.name.replace(STAGE_TAG, BACKUP_TAG, 1))
        with deferred():  # a signal waits for the swap and for the replaced set's deletion (no half-deleted backup)
            committed = _swap(stage, out_dir, backup)
            note_written(str(out_dir))
            shutil.rmtree(backup, ignore_errors=True)
    except BaseException as exc:
        if isinstance(exc, Interrupted) and not committed:
            exc.outcomes.append(f"{out_dir} left as it was")
        if not committed:
            if stage is not None:
                shutil.rmtree(stage, ignore_errors=True)
            for folder in reversed(created):
                with contextlib.suppress(OSError):
                    folder.rmdir()
        if isinstance(exc, OSError):
            raise InputFileError(f"{out_dir}: cannot write: {exc.strerror or exc}") from None
        raise


def _swap(stage: Path, out_dir: Path, backup: Path) -> bool:
    """Put ``stage`` in the place of ``out_dir`` (moved to ``backup``); on a failure put it back. Returns True."""
    if not out_dir.exists():
        os.rename(stage, out_dir)  # one step: the folder appears complete
        return True
    os.rename(out_dir, backup)
    try:
        os.rename(stage, out_dir)
    except BaseException:
        os.rename(backup, out_dir)
        raise
    return True


def json_safe(value):
    """``value`` with NaN / inf floats replaced by None and tuples by lists, recursively (for JSON)."""
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):  # numpy scalar
        return json_safe(value.item())
    return value
