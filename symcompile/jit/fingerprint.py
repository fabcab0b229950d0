"""The fingerprint of what generates a kind of C: the source of its generator's static import closure.

`fingerprint("symcompile.emit.scene_kernel")` hashes every symcompile module that
module imports, directly or through others, at any depth of its code
(imports inside functions too: the generators import sympy's half lazily),
every non-Python file in those modules' package folders (C text pasted into
kernels, templates), and sympy's version.  Derived from the imports, it cannot
fall out of step with the code the way a list kept by hand did; a module
outside the closure (the CLI, the runtimes) does not invalidate the C.
A package's `__init__` is followed only where the code takes a name from it
(`from a import f`, f not a module): importing a.b runs it, but what the
generator uses is a.b (`symcompile/__init__` re-exports the whole API).

Parsing ~20 modules costs ~40 ms, which a warm process must not pay on its
first render: each file's imports are memoised in the cache by the file's
SHA-256 (`imports.json`), so a warm process only reads and hashes the files.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib.util
import json
import os
from importlib.metadata import version
from pathlib import Path

from symcompile.jit.build import CacheError, cache_dir, write_file

PACKAGE = "symcompile"
ROOT = Path(__file__).resolve().parents[2]  # the folder that holds the package
_MEMO_ENTRIES = 400  # files' import lists kept in imports.json (~80 files; each edit adds one, the oldest go)


def _read(path: Path) -> bytes:
    """A file's bytes (tests replace it to change a module without touching the tree)."""
    return path.read_bytes()


@functools.cache
def fingerprint(module: str) -> str:
    """16 hex digits naming the source that generates the C of `module` (computed once per process)."""
    return compute(module, ROOT, PACKAGE)


def compute(module: str, root: Path, package: str, memo: Path | None = None) -> str:
    """`fingerprint` of `module` in the package `package` under `root`, uncached; `memo`: the imports
    memo (default: `imports.json` in the kernel cache)."""
    memo = cache_dir() / "imports.json" if memo is None else memo
    known = _load_memo(memo)
    entries = len(known)
    sources = closure(module, root, package, known)
    if len(known) != entries:
        _save_memo(memo, known)
    h = hashlib.sha256(f"sympy {_sympy_version()}\n".encode())
    data_files = {path: _read(path) for path in _data_files(list(sources), root)}
    for path, data in sorted({**sources, **data_files}.items()):
        h.update(path.relative_to(root).as_posix().encode() + b"\0" + data + b"\0")
    return h.hexdigest()[:16]


def closure(module: str, root: Path, package: str,
            known: dict[str, list[list[str]]] | None = None) -> dict[Path, bytes]:
    """The source files (and their bytes) of `module` and of every `package` module it imports.

    `known` maps a file's SHA-256 to its imports (`_imports`); a file not in
    it is parsed and added."""
    known = {} if known is None else known
    files: dict[str, Path | None] = {}

    def file_of(name: str) -> Path | None:  # memoised: the scene's closure asks ~200 times, mostly misses
        if name not in files:
            files[name] = _module_file(name, root)
        return files[name]

    sources: dict[Path, bytes] = {}
    pending = [module]
    while pending:
        path = file_of(pending.pop())
        if path is None or path in sources:
            continue
        data = sources[path] = _read(path)
        digest = hashlib.sha256(data).hexdigest()
        imports = known.get(digest)
        if imports is None:
            imports = known[digest] = _imports(data, path)
        for choices in imports:
            inside = [n for n in choices if n == package or n.startswith(package + ".")]
            if len(inside) == 2 and (parent := file_of(inside[1])) is not None and parent.name != "__init__.py":
                inside = inside[1:]  # names taken from a plain module: none of them is a module
            pending.extend(next(([n] for n in inside if file_of(n) is not None), []))
    return sources


def _imports(data: bytes, path: Path) -> list[list[str]]:
    """Every import anywhere in the file, as the modules it may name, first choice first: `from a import b`
    names the module a.b if there is one, else a (b is a name a defines)."""
    found: set[tuple[str, ...]] = set()
    for node in ast.walk(ast.parse(data, str(path))):
        if isinstance(node, ast.Import):
            found.update((alias.name,) for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            found.update((f"{node.module}.{alias.name}", node.module) for alias in node.names)
    return [list(choices) for choices in sorted(found)]


def _sympy_version() -> str:
    """sympy's release.py (its version), read without importing sympy: importlib.metadata takes ~7 ms."""
    spec = importlib.util.find_spec("sympy")
    for folder in (spec.submodule_search_locations or []) if spec else []:
        try:
            return (Path(folder) / "release.py").read_text().strip()
        except OSError:
            pass
    return version("sympy")


def _module_file(name: str, root: Path) -> Path | None:
    base = root.joinpath(*name.split("."))
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None  # a name imported from a module (a class, a function), not a module of its own


def _data_files(files: list[Path], root: Path) -> list[Path]:
    """The non-Python files in the closure's package folders and their subfolders that are not packages."""
    found: set[Path] = set()
    for folder in {f.parent for f in files}:
        for dirpath, dirnames, filenames in os.walk(folder):
            here = Path(dirpath)
            dirnames[:] = sorted(d for d in dirnames if not d.startswith((".", "__pycache__"))
                                 and not (here / d / "__init__.py").exists())
            found.update(here / f for f in filenames if not f.endswith((".py", ".pyc")) and not f.startswith("."))
    return sorted(found)


def _load_memo(path: Path) -> dict[str, list[list[str]]]:
    try:
        memo = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}  # no memo yet, or a damaged one: parse again
    if not isinstance(memo, dict) or not all(isinstance(v, list) and all(
            isinstance(c, list) and c and all(isinstance(n, str) for n in c) for c in v) for v in memo.values()):
        return {}
    return memo


def _save_memo(path: Path, known: dict[str, list[list[str]]]) -> None:
    """Write the memo back; one that cannot be written only costs the next process the parsing."""
    try:
        write_file(path, json.dumps(dict(list(known.items())[-_MEMO_ENTRIES:])).encode())
    except CacheError:
        pass
