"""Results that take seconds to compute and never change for the same inputs, kept in
files so that every process (each batch worker, each ``amoeba-bullet run``) computes them
once per machine instead of once per process: the planner catalogue's reconfiguration
envelopes (2-3 CPU s) and the oracle's path lengths of a scene (about 1 CPU s each).

An entry is a small JSON file named by the SHA-256 of its inputs *and* of the source files
of the code that computes it, so a changed input or a changed algorithm makes a new entry
and a stale one is never read. Files are written to a temporary name and renamed, so two
processes writing the same entry at once leave one whole file; an unreadable entry is
computed again.

The folder is ``$AMOEBA_BULLET_CACHE``, else ``$XDG_CACHE_HOME/amoeba-bullet``, else
``~/.cache/amoeba-bullet``; ``AMOEBA_BULLET_CACHE=off`` turns the files off (every process
computes again). A folder that cannot be written is the same as off.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path

#: Value of ``AMOEBA_BULLET_CACHE`` that turns the file cache off.
OFF = "off"

#: Bumped when the layout of the entries changes.
FORMAT = 1


def cache_dir() -> Path | None:
    """The cache folder, or None when the cache is off."""
    env = os.environ.get("AMOEBA_BULLET_CACHE")
    if env is not None:
        return None if env.strip().lower() in (OFF, "") else Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "amoeba-bullet"


@functools.lru_cache(maxsize=32)
def source_digest(modules: tuple[str, ...]) -> str:
    """SHA-256 of the source files of ``modules`` (dotted names of this project's
    modules), read once per process."""
    import importlib.util

    h = hashlib.sha256()
    for name in modules:
        spec = importlib.util.find_spec(name)
        if spec is None or spec.origin is None:
            raise ValueError(f"disk cache: no source for module {name!r}")
        h.update(name.encode())
        h.update(Path(spec.origin).read_bytes())
    return h.hexdigest()


def entry_key(kind: str, inputs, code: Iterable[str]) -> str:
    """The name of an entry: ``kind`` and the digest of ``inputs`` (anything JSON can
    write, in a stable order) and of the ``code`` modules' sources."""
    h = hashlib.sha256()
    h.update(f"{FORMAT}:{kind}:".encode())
    h.update(json.dumps(inputs, sort_keys=True, default=repr).encode())
    h.update(source_digest(tuple(code)).encode())
    return f"{kind}-{h.hexdigest()[:40]}"


def cached(kind: str, inputs, code: Iterable[str], compute: Callable[[], object]):
    """The value of ``compute()`` (JSON-writable) for these ``inputs`` and ``code``: read
    from the cache folder when an entry exists there, else computed and written."""
    folder = cache_dir()
    if folder is None:
        return compute()
    path = folder / f"{entry_key(kind, inputs, code)}.json"
    try:
        return json.loads(path.read_text(encoding="utf-8"))["value"]
    except (OSError, ValueError, KeyError, TypeError):
        pass
    value = compute()
    text = json.dumps({"kind": kind, "value": value})  # a value JSON cannot hold raises
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix=".json")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(text)
            os.replace(tmp, path)
        except OSError:
            Path(tmp).unlink(missing_ok=True)
            raise
    except OSError:
        pass  # a folder that cannot be written: computed every time, as with the cache off
    return value


def file_digest(path: str | os.PathLike) -> str:
    """SHA-256 of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


__all__ = ["OFF", "cache_dir", "cached", "entry_key", "file_digest", "source_digest"]
