"""The one store of generated C: committed scene kernels, gradient kernels, compiled functions.

Every kind of generated C (a `Kind`) is found the same way: the committed file
when the kind has a committed folder and the file's header names the current
fingerprint (`kernels/`), else a record in the cache, else generated now and
recorded; then built through the one JIT (`jit/build.py`) and loaded once per
process (`built`).

A record is one JSON file, `sources/<kind>/<name>_<digest>.json`:
`{"c": text, "sha256": of the text, "meta": {…}}`, where `meta` holds the
fields the kind declares (`Kind.fields`: name → type).  The digest hashes the
kind, the caller's key and the fingerprint of the kind's generator
(`jit/fingerprint.py`): changed source is a new record, never a stale one.

Failure policy, one for every kind:
- a record that is missing is generated; one that is damaged (not JSON, a bad
  sha256, a declared field missing or of the wrong type) is generated again and
  replaced, silently: the store repairs itself, nothing is lost but time;
- a record that cannot be written is reported once per process and cache as a
  `CacheWarning` (naming SYMCOMPILE_CACHE and the cause), and the C generated
  in memory is built all the same: the result is right, only the next process
  pays the generation again.  Whether the library itself can be built or
  loaded is `build`'s to say (a `CacheError` naming the cause).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import types
import typing
import warnings
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

from symcompile.jit import fingerprint as fingerprints
from symcompile.jit.build import CacheError, Library, build, cache_dir, write_file
from symcompile.locks import ProcessLock

T = TypeVar("T")
Generator = Callable[[], tuple[str, dict[str, Any]]]  # the C text and its metadata


class CacheWarning(UserWarning):
    """The store could not write a record: the C was built from memory, and is generated again next time."""


@dataclasses.dataclass(frozen=True)
class Kind:
    """One kind of generated C: its cache folder, the module that generates it, the metadata it keeps.

    `fields` maps each metadata name to its type: int, float, str, bool,
    list[X], tuple[X, …], dict[str, X], or a dict of fields (a nested record).
    `committed`: a folder of `<name>.c` files kept in the repository.
    """

    folder: str
    generator: str
    fields: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    committed: Path | None = None

    def __post_init__(self) -> None:
        if self.committed is not None and self.fields:
            raise ValueError("a committed file is C text alone: its kind can declare no metadata")


@dataclasses.dataclass(frozen=True)
class Source:
    c: str
    meta: dict[str, Any]


def fingerprint(kind: Kind) -> str:
    """The fingerprint of the kind's generator (the committed files' headers name it)."""
    return fingerprints.fingerprint(kind.generator)


def committed_path(kind: Kind, name: str) -> Path:
    if kind.committed is None:
        raise ValueError(f"kind {kind.folder!r} has no committed folder")
    return kind.committed / f"{name}.c"


def record_path(kind: Kind, name: str, key: str) -> Path:
    digest = hashlib.sha256(f"{kind.folder}\0{key}\0{fingerprint(kind)}".encode()).hexdigest()[:16]
    return cache_dir() / "sources" / kind.folder / f"{name}_{digest}.json"


def source(kind: Kind, name: str, key: str, generate: Generator) -> Source:
    """The C of `name` (and its metadata): committed, recorded, or generated now and recorded.

    `key` names everything besides the generator's source that the C depends
    on (a variant, a signature's digest and pattern)."""
    if kind.committed is not None:
        text = _committed(committed_path(kind, name), fingerprint(kind))
        if text is not None:
            return Source(text, {})
    path = record_path(kind, name, key)
    found = _read(path, kind.fields)
    if found is not None:
        return found
    c, meta = generate()
    _write(path, c, meta)
    return Source(c, meta)


_memo: dict[tuple, Any] = {}  # what `built` loaded, by kind, name, key, fingerprint and compiler settings
_memo_lock = ProcessLock()


def _library(lib: Library, _: Source) -> Any:
    return lib


def _default_flags(_: Source) -> Sequence[str]:
    return ()


def built(kind: Kind, name: str, key: str, generate: Generator, load: Callable[[Library, Source], T] = _library,
          flags: Callable[[Source], Sequence[str]] = _default_flags) -> T:
    """`load(library, source)` of the C of `name` built with `flags(source)`, once per process.

    The memo is looked up before anything is read or hashed (a render asks for
    its kernel every frame); compiler() and flags() depend on CC and
    SYMCOMPILE_CFLAGS alone, so those are part of its key."""
    memo_key = (kind.folder, name, key, fingerprint(kind), os.environ.get("CC"), os.environ.get("SYMCOMPILE_CFLAGS"))
    found = _memo.get(memo_key)
    if found is not None:
        return found
    src = source(kind, name, key, generate)
    result = load(build(name, src.c, tuple(flags(src))), src)
    with _memo_lock:
        return _memo.setdefault(memo_key, result)


def _committed(path: Path, current: str) -> str | None:
    """The committed C when its header's second line names the current fingerprint (`front end <fp>;`)."""
    try:
        text = path.read_text()
    except OSError:
        return None
    lines = text.split("\n", 2)
    return text if len(lines) > 1 and f"front end {current};" in lines[1] else None


def _read(path: Path, fields: Mapping[str, Any]) -> Source | None:
    """The record at `path`, or None when it is missing or damaged."""
    try:
        record = json.loads(path.read_bytes())
    except (OSError, ValueError):
        return None
    if not (isinstance(record, dict) and isinstance(record.get("c"), str) and isinstance(record.get("meta"), dict)):
        return None
    if hashlib.sha256(record["c"].encode()).hexdigest() != record.get("sha256"):
        return None
    if not _conforms(record["meta"], dict(fields)):
        return None
    return Source(record["c"], record["meta"])


_warned: set[Path] = set()


def _write(path: Path, c: str, meta: dict[str, Any]) -> None:
    record = {"c": c, "sha256": hashlib.sha256(c.encode()).hexdigest(), "meta": meta}
    try:
        write_file(path, json.dumps(record).encode())
    except CacheError as err:
        root = cache_dir()
        with _memo_lock:
            first = root not in _warned
            _warned.add(root)
        if first:
            warnings.warn(f"{err}; the generated C is built from memory and generated again by the next process "
                          "(this is said once per process)", CacheWarning, stacklevel=3)


def _conforms(value: Any, spec: Any) -> bool:
    """Whether a JSON value has the declared type (JSON's lists stand for tuples)."""
    if isinstance(spec, dict):
        return isinstance(value, dict) and all(k in value and _conforms(value[k], t) for k, t in spec.items())
    if spec is bool:
        return isinstance(value, bool)
    if spec is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if spec is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if spec is str:
        return isinstance(value, str)
    origin, args = typing.get_origin(spec), typing.get_args(spec)
    if origin is list:
        return isinstance(value, list) and all(_conforms(v, args[0]) for v in value)
    if origin is tuple:
        if not isinstance(value, list):
            return False
        if len(args) == 2 and args[1] is Ellipsis:
            return all(_conforms(v, args[0]) for v in value)
        return len(value) == len(args) and all(_conforms(v, t) for v, t in zip(value, args))
    if origin is dict:
        return isinstance(value, dict) and all(isinstance(k, str) and _conforms(v, args[1]) for k, v in value.items())
    if isinstance(spec, types.UnionType) or origin is typing.Union:
        return any(_conforms(value, t) for t in args)
    raise TypeError(f"a record field cannot be declared as {spec!r}")
