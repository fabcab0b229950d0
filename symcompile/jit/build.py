"""cffi build of generated kernels into a verified on-disk cache, with honest errors.

The cache key hashes the generated C, the compiler's identity, the flags, the
CPU, cffi's version and the Python ABI: a changed source, compiler or flag can
never load a stale library.  A built library is recorded with its size and
SHA-256 beside it and verified before every first load in a process: a
truncated or overwritten file (loading one crashes the interpreter with SIGBUS
or SIGTRAP) is rebuilt, never loaded.  Builds of one key take a file lock, so
concurrent processes (Dask workers, parallel test runs) build it once.
"""

from __future__ import annotations

import contextlib
import dataclasses
import fcntl
import functools
import hashlib
import importlib.util
import json
import os
import platform
import re
import shlex
import shutil
import subprocess
import sysconfig
import tempfile
import threading
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import cffi
from cffi.recompiler import make_c_source

from symcompile.emit.abi import CDEF, INFO
from symcompile.jit import scipy_loops
from symcompile.locks import ProcessLock

# No -ffast-math or relatives: NaN/inf semantics (the raw assembly's NaNs, numpy's
# special values) depend on IEEE arithmetic.  -fno-math-errno only stops sqrt() from
# setting errno; -march=native lets the vector types use this CPU's SIMD width
# (the key names the CPU); -ffp-contract=off keeps multiply-adds unfused.
DEFAULT_FLAGS = ("-O3", "-march=native", "-ffp-contract=off", "-fno-math-errno", "-fPIC", "-shared", "-Wno-psabi")
BUILD_RECIPE = "3"  # bump when _compile() changes how the command line is put together


class CompilerError(RuntimeError):
    """A kernel did not compile; carries the command line and the compiler's stderr."""

    def __init__(self, message: str, command: list[str], stderr: str):
        super().__init__(f"{message}\n  command: {shlex.join(command)}\n  stderr:\n{stderr}")
        self.message = message
        self.command = command
        self.stderr = stderr

    def __reduce__(self) -> tuple:
        return CompilerError, (self.message, self.command, self.stderr)  # survives pickling (Dask workers)


class CacheError(OSError):
    """The kernel cache cannot be used; the message names SYMCOMPILE_CACHE and the cause."""


@dataclasses.dataclass(frozen=True)
class Library:
    """A loaded kernel: cffi's `ffi` and `lib`, the file, and the kernel's `symc_info()`."""

    ffi: Any
    lib: Any
    path: Path
    info: dict


def cache_dir() -> Path:
    root = os.environ.get("SYMCOMPILE_CACHE")
    if root:
        return Path(root)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "symcompile"


def compiler() -> list[str]:
    """The C compiler command: $CC, else the one Python was built with."""
    return list(_split(os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc"))


@functools.lru_cache(maxsize=64)
def _split(text: str) -> tuple[str, ...]:
    return tuple(shlex.split(text))  # memoised: a render asks for the flags every call


@functools.cache
def vector_math_flags() -> tuple[str, ...]:
    """glibc's libmvec (vector sin, exp, …) on x86-64 Linux, where it is installed."""
    import ctypes.util

    if platform.machine() in ("x86_64", "AMD64") and ctypes.util.find_library("mvec"):
        return ("-DSYMC_USE_MVEC", "-lmvec")
    return ()


def flags(extra: Sequence[str] = ()) -> list[str]:
    """The default flags, then `extra` (a kernel's own, e.g. a lower -O for a huge one), then $SYMCOMPILE_CFLAGS."""
    return [*DEFAULT_FLAGS, *vector_math_flags(), *extra, *_split(os.environ.get("SYMCOMPILE_CFLAGS", ""))]


@functools.cache
def compiler_identity(command: tuple[str, ...]) -> str:
    exe = shutil.which(command[0])
    if exe is None:
        raise CompilerError(f"no C compiler found: {command[0]!r} is not on PATH "
                            "(install gcc, or set CC)", list(command), "")
    done = subprocess.run([*command, "--version"], capture_output=True, text=True)
    first = (done.stdout or done.stderr).splitlines()[:1]
    return f"{exe}: {first[0] if first else 'unknown'}"


@functools.cache
def cpu_identity() -> str:
    """The CPU model and feature flags: -march=native code must not load on another CPU."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return platform.processor() or platform.machine()
    fields = {k.strip(): v.strip() for k, v in (line.split(":", 1) for line in text.splitlines()[:40] if ":" in line)}
    return f"{fields.get('model name', platform.machine())} | {fields.get('flags', '')}"


def cache_key(source: str, command: list[str], cflags: list[str]) -> str:
    h = hashlib.sha256()
    for part in (BUILD_RECIPE, source, compiler_identity(tuple(command)), shlex.join(command), shlex.join(cflags),
                 cpu_identity(), cffi.__version__, sysconfig.get_config_var("EXT_SUFFIX")):
        h.update(part.encode() + b"\0")
    return h.hexdigest()[:20]


def _compile(module: str, source: str, target: Path, command: list[str], cflags: list[str],
             wrap: bool = True, files: dict[str, str] | None = None) -> None:
    """Compile into a temporary folder, then move the library into place atomically.

    `wrap`: the source is a kernel that cffi wraps into a module; else it is a
    whole CPython extension module already (`build_extension`), and `files`
    holds it and its local headers by name (the first is the source): they are
    written side by side, so the compiler reads the very text the key hashed
    and its messages name the shipped files.
    """
    with tempfile.TemporaryDirectory(prefix="symc-build-") as tmp:
        c_file = Path(tmp) / f"{module}.c"
        if wrap:
            ffi = cffi.FFI()
            ffi.cdef(CDEF)
            # what ffi.emit_c_code() does, minus its "generating …" print (and without
            # redirecting sys.stdout, which is not thread-safe: builds run in parallel)
            make_c_source(ffi, module, source, str(c_file), verbose=False)
        else:
            assert files, "an extension is built from its files (build_extension)"
            for name, text in files.items():
                (Path(tmp) / name).write_text(text, encoding="utf-8")
            c_file = Path(tmp) / next(iter(files))
        out = Path(tmp) / target.name
        libs = [f for f in cflags if f.startswith("-l")]  # after the source, for the linker
        cmd = [*command, *(f for f in cflags if f not in libs), f"-I{sysconfig.get_paths()['include']}",
               str(c_file), "-o", str(out), *libs]
        try:
            done = subprocess.run(cmd, capture_output=True, text=True)
        except OSError as err:
            raise CompilerError(f"could not run the C compiler: {err}", cmd, "") from None
        if done.returncode != 0:
            raise CompilerError(f"compiling {'kernel' if wrap else 'extension'} {module} failed "
                                f"(exit {done.returncode})", cmd, done.stderr)
        data = out.read_bytes()
        write_file(target, data)
        write_file(_record_path(target), json.dumps({"size": len(data), "sha256": hashlib.sha256(data).hexdigest()})
               .encode())


def write_file(path: Path, data: bytes) -> None:
    """Write a cache file atomically (its folder made if missing); errors name SYMCOMPILE_CACHE."""
    _prepare(path.parent)
    staged = path.with_name(f".{path.name}.{os.getpid()}.{threading.get_ident()}.tmp")
    try:
        staged.write_bytes(data)
        os.replace(staged, path)  # atomic: a concurrent loader sees all or nothing
    except OSError as err:
        with contextlib.suppress(OSError):  # on a read-only file system unlink fails too, file or none
            staged.unlink(missing_ok=True)
        raise CacheError(f"SYMCOMPILE_CACHE: cannot write {path} ({err.strerror or err}); "
                         "set SYMCOMPILE_CACHE to a writable directory") from None


def _record_path(target: Path) -> Path:
    return target.with_name(target.name + ".json")


def _verified(target: Path) -> bool:
    """True when the library is there and is the file that was built (size and SHA-256)."""
    try:
        record = json.loads(_record_path(target).read_text())
        data = target.read_bytes()
    except (OSError, ValueError):
        return False
    return isinstance(record, dict) and record.get("size") == len(data) and \
        record.get("sha256") == hashlib.sha256(data).hexdigest()


def _prepare(directory: Path) -> None:
    if directory.exists() and not directory.is_dir():
        raise CacheError(f"SYMCOMPILE_CACHE: {directory} is not a directory; "
                         "set SYMCOMPILE_CACHE to a writable directory")
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise CacheError(f"SYMCOMPILE_CACHE: cannot use {directory} as the kernel cache "
                         f"({err.strerror or err}); set SYMCOMPILE_CACHE to a writable directory") from None


@contextmanager
def _locked(target: Path) -> Iterator[None]:
    """An exclusive lock per library, across processes (a no-op where the cache is read-only)."""
    lock_path = target.with_name(target.name + ".lock")
    try:
        fd = os.open(lock_path, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError:
        yield  # read-only cache: nobody can build here anyway; the build reports the cause
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _discard(target: Path) -> None:
    for path in (target, _record_path(target)):
        if not path.exists():
            continue  # nothing to remove (an empty cache): on a read-only one, unlink fails all the same
        try:
            path.unlink(missing_ok=True)
        except OSError as err:
            raise CacheError(f"SYMCOMPILE_CACHE: the cached library {target} is damaged (its size or hash does "
                             f"not match the record of its build) and cannot be removed ({err.strerror or err}); "
                             "delete it, or set SYMCOMPILE_CACHE to a writable directory") from None


_lock = ProcessLock()
_loaded: dict[str, Any] = {}  # module name → Library (kernels) or module (extensions)


def build(name: str, source: str, extra_flags: Sequence[str] = ()) -> Library:
    """Compile (or find in the cache) the library of `source`; `name` labels its file."""
    return _cached(name, source, extra_flags, wrap=True)


def build_extension(name: str, source: Path, extra_flags: Sequence[str] = ()) -> Any:
    """The hand-written CPython extension module `name` (its `PyInit_<name>`) in the C file `source`,
    built and cached as kernels are.

    The file is read here, with the headers beside it that it includes by
    quotes (`#include "x.h"`, recursively): the key hashes all their text, so
    an edit to any of them builds anew.  The same key (source, compiler, flags,
    CPU, Python ABI), lock and verified record as `build`; the loaded module is
    returned.  The caller passes anything else the binary depends on (numpy's
    headers and version) as `extra_flags` (`-I`, `-D`), which the key includes.
    """
    files = c_files(Path(source))
    return _cached(name, "".join(f"{n}\0{t}\0" for n, t in files.items()), extra_flags, wrap=False, files=files)


# a header of the same folder (no "/": the build copies the folder's files flat into a temporary one)
_LOCAL_INCLUDE = re.compile(r'^[ \t]*#[ \t]*include[ \t]*"([^"/]+)"', re.MULTILINE)


def c_files(source: Path) -> dict[str, str]:
    """`source` and the headers it includes by quotes, found beside it: file name → text.

    The source comes first; an include that is not there is a CompilerError naming it.
    """
    root, files, pending = source.parent, {}, [source.name]
    while pending:
        name = pending.pop(0)
        if name in files:
            continue
        try:
            files[name] = (root / name).read_text(encoding="utf-8")
        except OSError as err:
            raise CompilerError(f"cannot read the C file {root / name}: {err.strerror or err}", [], "") from None
        pending += _LOCAL_INCLUDE.findall(files[name])
    return files


def _cached(name: str, source: str, extra_flags: Sequence[str], wrap: bool,
            files: dict[str, str] | None = None) -> Any:
    """The one build path: key, process memo, verified file or a locked build, then one load per process.

    `source` is what the key hashes: a kernel's C, or an extension's `files` joined."""
    command, cflags = compiler(), flags(extra_flags)
    key = cache_key(source, command, cflags)
    module = f"_symc_{name}_{key}"
    with _lock:
        if module in _loaded:
            return _loaded[module]
    directory = cache_dir()
    _prepare(directory)
    target = directory / f"{module}{sysconfig.get_config_var('EXT_SUFFIX')}"
    if not _verified(target):  # outside the process lock: parallel builds of different kernels
        with _locked(target):
            if not _verified(target):  # another process may have built it meanwhile
                _discard(target)
                _compile(module, source, target, command, cflags, wrap=wrap, files=files)
    with _lock:
        if module not in _loaded:
            if wrap:
                mod = _import(module, module, target, command, cflags, "kernel")
                info = json.loads(mod.ffi.string(getattr(mod.lib, INFO)()).decode())
                if info.get("scipy"):  # scipy.special's functions: their loops, before anyone can call it
                    scipy_loops.bind(target, info["scipy"])
                _loaded[module] = Library(mod.ffi, mod.lib, target, info)
            else:  # PyInit_<name>, whatever the file is called
                _loaded[module] = _import(name, module, target, command, cflags, "extension")
        return _loaded[module]


def _import(init_name: str, module: str, target: Path, command: list[str], cflags: list[str], what: str) -> Any:
    spec = importlib.util.spec_from_file_location(init_name, target)
    assert spec is not None and spec.loader is not None
    try:
        mod = importlib.util.module_from_spec(spec)
    except ImportError as err:  # e.g. a symbol the linker left unresolved
        target.unlink(missing_ok=True)  # never keep a library that cannot load
        raise CompilerError(f"{what} {module} compiled but does not load: {err}", [*command, *cflags], "") from None
    spec.loader.exec_module(mod)
    return mod


def compile_seconds(name: str, source: str, extra_flags: Sequence[str] = ()) -> float:
    """Wall time of compiling `source` from scratch (into a throw-away folder; nothing is cached)."""
    command, cflags = compiler(), flags(extra_flags)
    module = f"_symc_{name}_timing"
    with tempfile.TemporaryDirectory(prefix="symc-timing-") as tmp:
        start = time.perf_counter()
        _compile(module, source, Path(tmp) / f"{module}{sysconfig.get_config_var('EXT_SUFFIX')}", command, cflags)
        return time.perf_counter() - start
