"""The one store of generated C (jit/store.py) and the fingerprint of what generates it (jit/fingerprint.py)."""

from __future__ import annotations

import errno
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from symcompile import compile
from symcompile.jit import build as jb
from symcompile.jit import fingerprint as fp
from symcompile.jit import store

x, y = sp.symbols("x y")
KIND = store.Kind("probe", "symcompile.ir", {"n": int, "names": list[str], "pair": tuple[str, bool]})


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A fresh cache, and a store that has loaded and warned about nothing yet (a new process)."""
    monkeypatch.setenv("SYMCOMPILE_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(store, "_memo", {})
    monkeypatch.setattr(store, "_warned", set())
    return tmp_path / "cache"


class Generator:
    def __init__(self, meta: dict | None = None):
        self.calls = 0
        self.meta = meta or {"n": 3, "names": ["a", "b"], "pair": ["p", True]}

    def __call__(self) -> tuple[str, dict]:
        self.calls += 1
        return "int x;\n", self.meta


# --- records -------------------------------------------------------------------------------------------
def test_a_record_is_generated_once_then_read(cache):
    gen = Generator()
    first = store.source(KIND, "k", "key 1", gen)
    second = store.source(KIND, "k", "key 1", gen)
    assert gen.calls == 1 and first == second and second.meta["names"] == ["a", "b"]
    path = store.record_path(KIND, "k", "key 1")
    assert path.parent == cache / "sources" / "probe" and set(json.loads(path.read_text())) == {"c", "sha256", "meta"}
    store.source(KIND, "k", "key 2", gen)  # another key: another record
    assert gen.calls == 2


@pytest.mark.parametrize("damage", [
    "not json", "not an object", "bad sha256", "c not text", "no meta", "missing field", "int as text",
    "bool as int", "list of the wrong items", "tuple too short"])
def test_a_damaged_record_is_generated_again_and_replaced(cache, damage):
    gen = Generator()
    store.source(KIND, "k", "key", gen)
    path = store.record_path(KIND, "k", "key")
    record = json.loads(path.read_text())
    meta = record["meta"]
    if damage == "not json":
        path.write_text('{"c": "int x;')
    elif damage == "not an object":
        path.write_text("[1, 2]")
    else:
        if damage == "bad sha256":
            record["sha256"] = "0" * 64
        elif damage == "c not text":
            record["c"] = 5
        elif damage == "no meta":
            del record["meta"]
        elif damage == "missing field":
            del meta["names"]
        elif damage == "int as text":
            meta["n"] = "many"
        elif damage == "bool as int":
            meta["n"] = True
        elif damage == "list of the wrong items":
            meta["names"] = ["a", 2]
        else:
            meta["pair"] = ["p"]
        path.write_text(json.dumps(record))
    again = store.source(KIND, "k", "key", gen)  # neither a KeyError nor a TypeError
    assert gen.calls == 2 and again.c == "int x;\n" and again.meta["n"] == 3
    assert json.loads(path.read_text())["meta"] == {"n": 3, "names": ["a", "b"], "pair": ["p", True]}


@pytest.mark.parametrize("damage", [{"statements": "many"}, "no statements", "no census field"])
def test_a_compiled_functions_record_without_its_fields_is_regenerated(cache, damage):
    """Issue 28 item 17: a record whose sha matched but lacked `statements` was a KeyError on every run."""
    f = compile([x, y], sp.sin(x) * y + 1)
    a = np.linspace(0, 1, 5)
    want = f(a, 2.0)
    (path,) = (cache / "sources" / "functions").glob("*.json")
    record = json.loads(path.read_text())
    if damage == "no statements":
        del record["meta"]["statements"]
    elif damage == "no census field":
        del record["meta"]["census"]["dag_ops"]
    else:
        record["meta"].update(damage)
    path.write_text(json.dumps(record))
    store._memo.clear()  # as a new process would
    again = compile([x, y], sp.sin(x) * y + 1)
    assert np.array_equal(again(a, 2.0), want) and again.census == f.census
    assert isinstance(json.loads(path.read_text())["meta"]["statements"], int)


def test_the_committed_file_is_read_when_its_header_names_the_fingerprint(cache, tmp_path, monkeypatch):
    committed = store.Kind("committed", "symcompile.ir", committed=tmp_path / "kernels")
    (tmp_path / "kernels").mkdir()
    monkeypatch.setattr(store, "fingerprint", lambda kind: "abcd")
    gen = Generator({})
    path = store.committed_path(committed, "v")
    path.write_text("/* kernel v\n * front end abcd; regenerate\n */\nint y;\n")
    assert store.source(committed, "v", "v", gen).c.endswith("int y;\n") and gen.calls == 0
    path.write_text("/* kernel v\n * front end 0123; regenerate\n */\nint y;\n")  # stale
    assert store.source(committed, "v", "v", gen).c == "int x;\n" and gen.calls == 1
    assert store.source(committed, "v", "v", gen).c == "int x;\n" and gen.calls == 1  # recorded in the cache


# --- the failure policy ----------------------------------------------------------------------------------
def test_a_cache_that_cannot_take_records_still_builds_and_says_so_once(cache):
    cache.mkdir(parents=True)
    (cache / "sources").write_text("a file where the records' folder would be")
    a = np.linspace(0, 1, 7)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        f = compile([x, y], sp.cos(x) + y)
        g = compile([x, y], [x * y, sp.exp(x)])
        assert np.allclose(f(a, 1.0), np.cos(a) + 1.0) and np.allclose(g(a, 2.0)[1], np.exp(a))
        f.source((0, 0))
    said = [w for w in caught if issubclass(w.category, store.CacheWarning)]
    assert len(said) == 1, [str(w.message) for w in caught]
    message = str(said[0].message)
    assert message.startswith("SYMCOMPILE_CACHE: cannot") and "built from memory" in message
    assert "damaged" not in message


def test_a_read_only_empty_cache_is_not_called_damaged(cache, monkeypatch):
    """Issue 28 item 17: on a read-only file system every unlink fails (EROFS), even of a file that is not
    there; an empty cache said 'the cached library … is damaged … cannot be removed'.  Root writes
    anything, so the file system's refusals are simulated."""
    cache.mkdir(parents=True)
    real_unlink, real_write = Path.unlink, Path.write_bytes

    def refused(path: Path) -> bool:
        return path.is_relative_to(cache)

    def unlink(self, missing_ok=False):
        if refused(self):
            raise OSError(errno.EROFS, "Read-only file system", str(self))
        return real_unlink(self, missing_ok=missing_ok)

    def write_bytes(self, data):
        if refused(self):
            raise OSError(errno.EROFS, "Read-only file system", str(self))
        return real_write(self, data)

    monkeypatch.setattr(Path, "unlink", unlink)
    monkeypatch.setattr(Path, "write_bytes", write_bytes)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with pytest.raises(jb.CacheError) as err:
            compile([x], sp.sin(x) + 3)(np.ones(2))
    assert "damaged" not in str(err.value) and "Read-only file system" in str(err.value)
    assert str(err.value).startswith("SYMCOMPILE_CACHE: cannot write")
    said = [str(w.message) for w in caught if issubclass(w.category, store.CacheWarning)]
    assert len(said) == 1 and "damaged" not in said[0]


# --- the fingerprint ---------------------------------------------------------------------------------------
def _package(root: Path) -> None:
    files = {
        "pkg/__init__.py": "from pkg import other\n",  # parents' __init__ run but are not followed
        "pkg/gen.py": "import os\nfrom pkg import helper\n\n\ndef late():\n    from pkg.sub.deep import thing\n",
        "pkg/helper.py": "VALUE = 1\n",
        "pkg/sub/__init__.py": "",
        "pkg/sub/deep.py": "import pkg.helper\nthing = 2\n",
        "pkg/sub/table.c": "static int t[] = {1};\n",
        "pkg/sub/snippets/part.h": "#define A 1\n",
        "pkg/other.py": "import numpy\n",
        "pkg/elsewhere/__init__.py": "",
        "pkg/elsewhere/data.c": "int unrelated;\n",
    }
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)


def test_the_fingerprint_follows_the_static_import_closure(tmp_path):
    _package(tmp_path)
    memo = tmp_path / "imports.json"
    closure = fp.closure("pkg.gen", tmp_path, "pkg")
    assert sorted(p.relative_to(tmp_path).as_posix() for p in closure) == [
        "pkg/gen.py", "pkg/helper.py", "pkg/sub/deep.py"]
    before = fp.compute("pkg.gen", tmp_path, "pkg", memo)
    for name, changes in [("pkg/helper.py", True), ("pkg/sub/deep.py", True), ("pkg/sub/table.c", True),
                          ("pkg/sub/snippets/part.h", True), ("pkg/gen.py", True), ("pkg/other.py", False),
                          ("pkg/__init__.py", False), ("pkg/sub/__init__.py", False),
                          ("pkg/elsewhere/data.c", False)]:
        path = tmp_path / name
        text = path.read_text()
        path.write_text(text + "\n# changed\n")
        assert (fp.compute("pkg.gen", tmp_path, "pkg", memo) != before) == changes, name
        path.write_text(text)
        assert fp.compute("pkg.gen", tmp_path, "pkg", memo) == before, name
    (tmp_path / "pkg" / "sub" / "__pycache__").mkdir()
    (tmp_path / "pkg" / "sub" / "__pycache__" / "deep.cpython-311.pyc").write_bytes(b"\0")
    assert fp.compute("pkg.gen", tmp_path, "pkg", memo) == before


def test_a_warm_fingerprint_reads_the_imports_memo_instead_of_parsing(tmp_path, monkeypatch):
    _package(tmp_path)
    memo = tmp_path / "imports.json"
    cold = fp.compute("pkg.gen", tmp_path, "pkg", memo)
    assert len(json.loads(memo.read_text())) == 3  # one entry per file of the closure, by its hash

    def no_parsing(data, path):
        raise AssertionError(f"parsed {path}")

    monkeypatch.setattr(fp, "_imports", no_parsing)
    assert fp.compute("pkg.gen", tmp_path, "pkg", memo) == cold
    (tmp_path / "pkg" / "helper.py").write_text("from pkg import other\n")  # new text: parsed, not trusted
    with pytest.raises(AssertionError, match="helper.py"):
        fp.compute("pkg.gen", tmp_path, "pkg", memo)
    memo.write_text("[damaged")
    monkeypatch.undo()
    assert fp.compute("pkg.gen", tmp_path, "pkg", memo) != cold  # helper.py now imports other.py


def test_the_scene_fingerprint_changes_with_its_generator_not_with_the_cli(tmp_path, monkeypatch):
    scene = "symcompile.emit.scene_kernel"
    files = {p.relative_to(fp.ROOT).as_posix() for p in fp.closure(scene, fp.ROOT, fp.PACKAGE)}
    assert {"symcompile/derive/chambers.py", "symcompile/passes/pipeline.py", "symcompile/emit/vector.py",
            "symcompile/ir.py"} <= files
    assert not any(f.startswith(("symcompile/runtime/", "symcompile/jit/", "symcompile/cli")) for f in files)
    memo = tmp_path / "imports.json"
    before = fp.compute(scene, fp.ROOT, fp.PACKAGE, memo)
    real = fp._read
    for name, changes in [("derive/chambers.py", True), ("passes/hoist.py", True), ("cli.py", False),
                          ("runtime/frame.py", False)]:
        target = fp.ROOT / "symcompile" / name
        monkeypatch.setattr(fp, "_read", lambda p, target=target: real(p) + (b"\n#\n" if p == target else b""))
        assert (fp.compute(scene, fp.ROOT, fp.PACKAGE, memo) != before) == changes, name


def test_sympys_version_is_read_without_importing_sympy():
    import subprocess
    import sys
    from importlib.metadata import version

    assert version("sympy") in fp._sympy_version()
    code = "import sys; from symcompile.jit import fingerprint as f; f._sympy_version(); print('sympy' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout == "False\n"
