"""The hand-written C: shipped as package data, and exactly what the build compiles and keys on."""

from __future__ import annotations

import fnmatch
import shutil
from pathlib import Path

import pytest

import symcompile
import symcompile.jit.build as jb
from symcompile.runtime import call_arrays, ode, pixels, point, pool

PACKAGE = Path(symcompile.__file__).parent
RUNTIME_EXTENSIONS = {"symc_call_arrays": call_arrays, "symc_ode": ode, "symc_pool": pool, "symc_pixels": pixels}


def _c_files_in_package() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*") if p.suffix in (".c", ".h") and "csrc" in p.parts)


def test_every_c_file_is_package_data():
    """pyproject's package-data globs (relative to their package's folder, as setuptools reads them) match
    every .c/.h file under a csrc/ folder: a non-editable install ships them all."""
    tomllib = pytest.importorskip("tomllib")
    pyproject = PACKAGE.parent / "pyproject.toml"
    if not pyproject.exists():
        pytest.skip("an installed copy: no pyproject.toml beside the package")
    globs = tomllib.loads(pyproject.read_text())["tool"]["setuptools"]["package-data"]
    files = _c_files_in_package()
    assert files
    for f in files:
        shipped = [g for package, patterns in globs.items() for g in patterns
                   if f.is_relative_to(base := PACKAGE.parent.joinpath(*package.split(".")))
                   and fnmatch.fnmatch(f.relative_to(base).as_posix(), g)]
        assert shipped, f"{f.relative_to(PACKAGE)} is not in [tool.setuptools.package-data]"


@pytest.mark.parametrize("name", sorted(RUNTIME_EXTENSIONS))
def test_each_runtime_extension_is_built_from_its_shipped_file(name):
    module = RUNTIME_EXTENSIONS[name]
    if module is pool and not pool.available():
        pytest.skip("the native hand-off is Linux only")
    source = module.SOURCE
    assert source.is_file() and source.parent == PACKAGE / "runtime" / "csrc"
    files = jb.c_files(source)
    assert next(iter(files)) == source.name and files[source.name] == source.read_text()
    built = Path(module.module().__file__)
    # the loaded library is the one keyed on the shipped text (and the flags the module passes)
    key = built.name.removeprefix(f"_symc_{name}_").split(".")[0]
    flags = jb.flags(_extra_flags(module))
    assert key == jb.cache_key("".join(f"{n}\0{t}\0" for n, t in files.items()), jb.compiler(), flags)


def _extra_flags(module) -> tuple[str, ...]:
    import numpy as np

    if module in (call_arrays, ode):
        return (f"-I{np.get_include()}", f'-DSYMC_NUMPY_VERSION="{np.__version__}"')
    if module is pixels:
        return (f"-I{np.get_include()}", f'-DSYMC_NUMPY_VERSION="{np.__version__}"', "-fno-trapping-math")
    if module is pool:
        return ("-pthread", f"-DSYMC_MAX_HELPERS={pool.MAX_HELPERS}")
    return ()


def test_the_shared_header_is_read_and_keyed_with_each_file_that_includes_it():
    assert "off_caller_cpu.h" in jb.c_files(pool.SOURCE)


def test_numpy_extensions_know_the_numpy_they_were_built_for():
    import numpy as np

    assert call_arrays.module().numpy_version == ode.module().numpy_version == np.__version__
    assert pixels.module().numpy_version == np.__version__


def test_the_one_state_call_is_a_part_of_the_call_arrays_extension():
    """One build on a cold cache, not two: the one-state call's C is a header call_arrays.c includes."""
    assert point.module() is call_arrays.module() and callable(point.point_call())
    assert "point_call.h" in jb.c_files(call_arrays.SOURCE)


def test_an_edit_to_a_c_file_or_its_header_builds_anew(tmp_path, monkeypatch):
    monkeypatch.setenv("SYMCOMPILE_CACHE", str(tmp_path / "cache"))
    folder = tmp_path / "csrc"
    shutil.copytree(pool.SOURCE.parent, folder)
    source = folder / pool.SOURCE.name
    flags = _extra_flags(pool)
    first = Path(jb.build_extension("symc_pool", source, flags).__file__)
    assert first.name == Path(pool.module().__file__).name  # the same text, elsewhere: the same key
    header = folder / "off_caller_cpu.h"
    header.write_text(header.read_text() + "/* an edit */\n")
    second = Path(jb.build_extension("symc_pool", source, flags).__file__)
    source.write_text(source.read_text() + "/* another */\n")
    third = Path(jb.build_extension("symc_pool", source, flags).__file__)
    assert len({first, second, third}) == 3 and second.parent == third.parent == tmp_path / "cache"


def test_an_extension_that_does_not_compile_names_its_file_command_and_stderr(tmp_path, monkeypatch):
    monkeypatch.setenv("SYMCOMPILE_CACHE", str(tmp_path / "cache"))
    (tmp_path / "broken.h").write_text("this is not C;\n")
    (tmp_path / "broken.c").write_text('#include "broken.h"\n')
    with pytest.raises(jb.CompilerError) as err:
        jb.build_extension("symc_broken", tmp_path / "broken.c", ("-DSOMETHING=1",))
    assert "compiling extension" in err.value.message
    assert "broken.h" in err.value.stderr and "error" in err.value.stderr  # the shipped names, not a key's
    assert "-DSOMETHING=1" in err.value.command and "command:" in str(err.value)


def test_a_missing_header_is_a_clear_error(tmp_path):
    (tmp_path / "lonely.c").write_text('#include "nowhere.h"\n')
    with pytest.raises(jb.CompilerError, match="cannot read the C file .*nowhere.h"):
        jb.c_files(tmp_path / "lonely.c")


def test_the_emitters_c_files_are_what_kernels_paste():
    """Every file of emit/csrc is pasted as it is, its placeholders filled in for the kernel's real type
    (emit/reals.py): vector_base.h (and, in a double kernel, vector_stores.h) into every kernel,
    <registry>/<name>.h for a call of <name>; none is left unread."""
    from symcompile.emit import ctext, printer, streams, vector
    from symcompile.emit.reals import F32, F64
    from symcompile.jit.scene_kernels import committed_path
    from symcompile.variant import Variant

    files = sorted(p.relative_to(ctext.CSRC).as_posix() for p in ctext.CSRC.rglob("*") if p.suffix in (".c", ".h"))
    assert ctext.CSRC == PACKAGE / "emit" / "csrc" and len(files) == 29
    base, stores = ((ctext.CSRC / name).read_text() for name in ("vector_base.h", "vector_stores.h"))
    assert vector.VECTOR_BASE == F64.typed(base) + stores and vector.vector_base(F32) == F32.typed(base)
    assert "@" not in vector.vector_base(F32) and "double" not in vector.vector_base(F32)
    registries = {"scalar": printer.HELPERS, "vector": vector.VECTOR_HELPERS, "streams": streams.HELPERS}
    for f in files:
        if f in ("vector_base.h", "vector_stores.h"):
            continue
        folder, name = f.removesuffix(".h").split("/")
        shipped, text = F64.typed((ctext.CSRC / f).read_text()), registries[folder][name]
        # symc_stage's default stream size comes first, from streams.STREAM_BYTES (one number for C and numpy)
        assert text == shipped or name == "symc_stage" and text.endswith(shipped), f
    kernel = committed_path(Variant()).read_text()
    for pasted in (vector.VECTOR_BASE, vector.VECTOR_HELPERS["vmax"], printer.HELPERS["symc_min"]):
        assert pasted in kernel


def test_the_scene_fingerprint_hashes_the_pasted_c(tmp_path, monkeypatch):
    """The C text the emitter pastes (emit/csrc/) is part of what generates the scene's C."""
    from symcompile.jit import fingerprint

    real = fingerprint._read
    header = PACKAGE / "emit" / "csrc" / "vector" / "vsqrt.h"
    memo = tmp_path / "imports.json"
    before = fingerprint.compute("symcompile.emit.scene_kernel", fingerprint.ROOT, "symcompile", memo)
    monkeypatch.setattr(fingerprint, "_read", lambda path: real(path) + (b"\n" if path == header else b""))
    assert fingerprint.compute("symcompile.emit.scene_kernel", fingerprint.ROOT, "symcompile", memo) != before
