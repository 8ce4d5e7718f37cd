"""Safe output files: atomic, with the user's umask, and never over a file ftw did not write.

The rules, which every command that writes follows:

* A regular file is written to a temporary file beside it and renamed over it only when whole,
  so a result is either absent or complete.  A symlink is followed (its target is written).
  Devices and FIFOs (``/dev/null``, a named pipe) are written through, never replaced.
* New files get the mode the user's umask gives (0644 under umask 022); a file replaced keeps
  its mode.
* ftw overwrites a regular file only if it wrote that file itself, for the same configuration,
  and nobody changed it since.  It keeps that record in ``.ftw-manifest.json`` in the file's
  folder (name → SHA-256 and configuration key).  Anything else needs ``force=True`` (the
  command line's ``--force``).
* Any failure to write is a :class:`~ftw._validation.FtwInputError` naming the argument (the
  option) that gave the path, with the operating system's reason.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import re
import stat
import tempfile
from pathlib import Path

from ftw._validation import FtwInputError

__all__ = [
    "MANIFEST",
    "OutputGuard",
    "atomic_write",
    "config_key",
    "is_special",
    "stream_fd",
    "CLOSED_AT_START",
    "json_ready",
    "check_output_folder",
    "check_output_path",
    "lock_folder",
    "umask_mode",
]

MANIFEST = ".ftw-manifest.json"


def json_ready(value):
    """``value`` with every NaN or infinite float as None: strict JSON has neither.

    An unresolved area, an undefined ratio and the infinite limit of a free joint become null.
    """
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    return value


def config_key(config) -> str:
    """A short stable hash of a JSON-ready configuration (robot, limits, method, version...)."""
    from ftw import __version__

    text = json.dumps({"config": config, "version": __version__}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def umask_mode() -> int:
    """The mode a new file gets from the user's umask (0o666 & ~umask)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


# Standard descriptors that were closed when ftw started (``ftw ... >&-``): the command line
# fills them with /dev/null so that no file of ftw's takes their number, and a path naming one
# (/dev/stdout) is refused rather than written to /dev/null.
CLOSED_AT_START: set[int] = set()


def stream_fd(path) -> int | None:
    """The descriptor that ``path`` names if it is /dev/stdout, /dev/stderr, /dev/fd/N or /proc/self/fd/N.

    Such a path is written through the descriptor ftw inherited, as the shell opened it (``>``,
    ``>>`` or a pipe): opening the name again would truncate a file redirected with ``>>``, and
    the name of a pipe does not resolve to a path.  Spelled as given, up to redundant separators
    (``/dev//stdout``); other names of the same file (``/proc/1234/fd/1``) are written as files.
    """
    text = os.path.normpath(os.fspath(path)) if path is not None and os.fspath(path) else ""
    if text.startswith("//"):  # normpath keeps two leading slashes (POSIX leaves them to the system)
        text = "/" + text.lstrip("/")
    named = {"/dev/stdin": 0, "/dev/stdout": 1, "/dev/stderr": 2}.get(text)
    if named is not None:
        return named
    match = re.fullmatch(r"/(?:dev/fd|proc/self/fd)/(\d+)", text)
    return int(match.group(1)) if match else None


def is_special(path) -> bool:
    """Whether ``path`` (after symlinks) exists and is neither a regular file nor a folder.

    A name of an inherited descriptor (:func:`stream_fd`) is special whatever it is open on.
    """
    if stream_fd(path) is not None:
        return True
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return not (stat.S_ISREG(mode) or stat.S_ISDIR(mode))


def _reason(error: OSError) -> str:
    return error.strerror or error.__class__.__name__


def _check_name_length(path: Path, argument: str, extra: int = 0) -> None:
    try:
        most = os.pathconf(
            next((p for p in [path.parent, *path.parents] if p.exists()), Path(".")), "PC_NAME_MAX"
        )
    except (OSError, ValueError):
        most = 255
    if len(os.fsencode(path.name)) + extra > most:
        raise FtwInputError(
            argument, f"the file name is too long ({len(path.name)} characters; at most {most - extra})"
        )


def refuse_folder_name(text: str, argument: str) -> None:
    """A file name ending in a separator names a folder (Path() would drop the slash and write a file)."""
    if text.endswith(os.sep):
        stem = text.rstrip(os.sep)
        if stem and os.path.isfile(stem):  # arm.toml/: a file, with a separator after it
            raise FtwInputError(argument, f"{text} ends in '{os.sep}', but {stem} is a file, not a folder")
        example = "out.png" if argument.lstrip("-") == "plot" else "out.csv"
        raise FtwInputError(argument, f"{text} names a folder; give a file name (such as {text}{example})")


def check_output_path(path, argument: str) -> Path:
    """Refuse an empty path, a folder, or a path whose parent is a file, before any work."""
    text = os.fspath(path) if path is not None else ""
    if not text.strip():
        raise FtwInputError(argument, "expected a file name, got an empty path")
    if stream_fd(text) is not None:
        _check_stream(text, argument)
        return Path(text)
    refuse_folder_name(text, argument)
    path = Path(os.path.realpath(text))
    if os.path.islink(text) and not path.parent.is_dir():
        # A dangling link into a folder that does not exist: ftw would create folders there.
        raise FtwInputError(
            argument, f"{text} is a symbolic link to {path}, whose folder {path.parent} does not exist"
        )
    # room for the ".partial" journal folder and the ".json" twin beside a sweep's CSV
    _check_name_length(path, argument, extra=len(".partial"))
    if path.name == MANIFEST or path.with_suffix(".json").name == MANIFEST:
        raise FtwInputError(
            argument, f"{MANIFEST} is ftw's record of the files it wrote; choose another name"
        )
    if path.is_dir():
        raise FtwInputError(argument, f"{text} is a folder; give a file name")
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise FtwInputError(argument, f"cannot write {text}: {parent} is a file, not a folder")
            if not path.exists():  # a new file (an existing one, /dev/null say, is written as it is)
                if not os.access(parent, os.W_OK | os.X_OK):
                    raise FtwInputError(argument, f"cannot write {text}: permission denied in {parent}")
                _probe_folder(parent, text, argument)
            break
    return path


def _check_stream(text: str, argument: str) -> None:
    """Refuse a descriptor name (/dev/stdout, /dev/fd/3) that is not open for writing."""
    fd = stream_fd(text)
    if fd in CLOSED_AT_START:
        raise FtwInputError(argument, f"cannot write {text}: that descriptor was closed when ftw started")
    try:
        import fcntl
    except ImportError:  # not POSIX: the write itself will tell
        return
    try:
        flags = fcntl.fcntl(fd, fcntl.F_GETFL)
    except OSError:
        raise FtwInputError(argument, f"cannot write {text}: that descriptor is not open") from None
    if flags & os.O_ACCMODE == os.O_RDONLY:
        raise FtwInputError(argument, f"cannot write {text}: that descriptor is open for reading only")


def _probe_folder(folder: Path, text: str, argument: str) -> None:
    """Create and remove a file of ftw's own in ``folder``: a folder ftw cannot write is refused now.

    ``folder`` is the first existing one on the way to a new file.  Permissions alone do not tell
    (root passes every access test, and /proc or a read-only mount refuse anyway); the atomic write
    creates a file beside its target just like this one.  If the probe cannot be removed again (an
    append-only folder) it stays, named ``.ftw-probe-*``.
    """
    try:
        handle, name = tempfile.mkstemp(prefix=".ftw-probe-", dir=folder)
    except OSError as error:
        raise FtwInputError(argument, f"cannot write {text}: {error.strerror or error}") from None
    os.close(handle)
    with contextlib.suppress(OSError):
        os.unlink(name)


def check_output_folder(folder, argument: str) -> Path:
    """Refuse an empty path or one that is a file (a folder to write into), before any work."""
    text = os.fspath(folder) if folder is not None else ""
    if not text.strip():
        raise FtwInputError(argument, "expected a folder, got an empty path")
    path = Path(os.path.realpath(text))
    # the figures inside get names of their own (fig5_w0.png ...): room for the longest
    _check_name_length(path, argument)
    _check_name_length(path / "fig7_exact_front.png", argument)
    if path.exists() and not path.is_dir():
        raise FtwInputError(argument, f"{text} is a file, not a folder")
    for existing in [path, *path.parents]:
        if existing.exists():
            if not existing.is_dir():
                raise FtwInputError(argument, f"cannot create {text}: {existing} is a file, not a folder")
            if not os.access(existing, os.W_OK | os.X_OK):
                raise FtwInputError(argument, f"cannot write into {text}: permission denied in {existing}")
            break
    return path


@contextlib.contextmanager
def atomic_write(path, mode: str = "w", *, argument: str = "out", **kwargs):
    """Open ``path`` for writing so that it appears whole or not at all (see the module rules)."""
    shown = os.fspath(path)
    if not shown:
        raise FtwInputError(argument, "expected a file name, got an empty path")
    fd = stream_fd(shown)
    if fd is not None:  # the descriptor as inherited: a pipe, a terminal, a file opened with >>
        try:
            with open(os.dup(fd), mode, **kwargs) as file:
                yield file
        except BrokenPipeError:
            raise  # the reader has what it wanted (`| head`): the command line exits 0
        except OSError as error:
            raise FtwInputError(argument, f"cannot write {shown} ({_reason(error)})") from None
        return
    target = Path(os.path.realpath(shown))
    if is_special(target):
        try:
            with open(target, mode, **kwargs) as file:
                yield file
        except OSError as error:
            raise FtwInputError(argument, f"cannot write {shown} ({_reason(error)})") from None
        return
    if target.is_dir():
        raise FtwInputError(argument, f"{shown} is a folder; give a file name")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        # A short name of its own (a long target name plus a suffix could exceed NAME_MAX), created
        # with mode 0666 so that the kernel applies the umask (no process-wide umask call).
        temporary = _temporary(target)
    except OSError as error:
        raise FtwInputError(argument, f"cannot write {shown} ({_reason(error)})") from None
    try:
        with contextlib.suppress(FileNotFoundError):
            os.chmod(temporary, stat.S_IMODE(os.stat(target).st_mode))
        with open(temporary, mode, **kwargs) as file:
            yield file
            file.flush()
            os.fsync(file.fileno())
        os.replace(temporary, target)
    except OSError as error:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise FtwInputError(argument, f"cannot write {shown} ({_reason(error)})") from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise


def _temporary(target: Path) -> Path:
    for _ in range(100):
        path = target.parent / f".ftw-{os.urandom(6).hex()}.tmp"
        try:
            os.close(os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
        except FileExistsError:
            continue
        return path
    raise FileExistsError(f"no free temporary name in {target.parent}")


@contextlib.contextmanager
def lock_folder(folder):
    """Hold an exclusive lock on ``folder`` (flock on the directory) for a short update."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not on Linux or macOS
        yield
        return
    descriptor = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(descriptor, fcntl.LOCK_EX)
        yield
    finally:
        os.close(descriptor)


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as file:
        for block in iter(lambda: file.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _read_manifest(folder: Path) -> dict:
    try:
        data = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError, UnicodeDecodeError):
        return {}
    if not isinstance(data, dict) or data.get("written_by") != "ftw":
        return {}
    files = data.get("files", {})
    return files if isinstance(files, dict) else {}


def _check_manifest(folder: Path, argument: str) -> None:
    """Refuse a folder whose manifest ftw could not keep: not ftw's, or not writable."""
    path = folder / MANIFEST
    if path.is_dir() or (path.exists() and not _is_ftw_manifest(path)):
        raise FtwInputError(
            argument, f"{path} is not ftw's record of its files; move it away (ftw keeps that name for it)"
        )


def _is_ftw_manifest(path: Path) -> bool:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, UnicodeDecodeError):
        return False
    return isinstance(data, dict) and data.get("written_by") == "ftw"


class OutputGuard:
    """The files one configuration of one command may write, checked before any work is done.

    Parameters
    ----------
    config : str
        The configuration key (:func:`config_key`) of what is being written.
    force : bool
        Replace files ftw did not write for this configuration (``--force``).
    argument : str
        The option that gave the paths, for messages (``"out"``, ``"plot"``).
    """

    def __init__(self, config: str, *, force: bool = False, argument: str = "out"):
        self.config = config
        self.force = force
        self.argument = argument

    def owned(self, path) -> bool:
        """Whether ftw wrote ``path`` for this configuration and it is unchanged since."""
        path = Path(os.path.realpath(path))
        entry = _read_manifest(path.parent).get(path.name)
        try:
            return bool(entry) and entry.get("config") == self.config and entry.get("sha256") == _sha256(path)
        except OSError:
            return False

    def check(self, *paths) -> None:
        """Refuse now if writing any of ``paths`` would replace a file ftw may not replace."""
        for path in paths:
            shown = os.fspath(path)
            if stream_fd(shown) is not None:
                continue
            real = Path(os.path.realpath(shown))
            if is_special(real):
                continue
            _check_manifest(real.parent, self.argument)
            if not real.exists():
                continue
            if real.is_dir():
                raise FtwInputError(self.argument, f"{shown} is a folder; give a file name")
            if self.force or self.owned(real):
                continue
            raise FtwInputError(
                self.argument,
                f"{shown} exists and ftw did not write it with these settings (a file from an earlier "
                "version of ftw counts as other settings); use --force to replace it, or choose another path",
            )

    @contextlib.contextmanager
    def write(self, path, mode: str = "w", **kwargs):
        """:func:`atomic_write` after :meth:`check`, then record the file in the manifest."""
        self.check(path)
        with atomic_write(path, mode, argument=self.argument, **kwargs) as file:
            yield file
        self.record(path)

    def record(self, path) -> None:
        """Note in the folder's manifest that ftw wrote ``path`` for this configuration."""
        if stream_fd(path) is not None:
            return
        real = Path(os.path.realpath(path))
        if is_special(real):
            return
        try:
            digest = _sha256(real)
            with lock_folder(real.parent):
                files = _read_manifest(real.parent)
                files[real.name] = {"config": self.config, "sha256": digest}
                with atomic_write(real.parent / MANIFEST, argument=self.argument) as file:
                    json.dump({"written_by": "ftw", "files": files}, file, indent=1, sort_keys=True)
        except (OSError, FtwInputError) as error:
            # The file itself is written and whole; only the record failed.  Say so and go on.
            from ftw._validation import warn

            warn(f"{self.argument}: wrote {path} but could not record it in {MANIFEST} ({error})")
