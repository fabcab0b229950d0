"""The cffi build: cache keys, stale sources, compiler errors."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

import numpy as np
import pytest

import symcompile.jit.build as jb
import symcompile.jit.scene_kernels as js
from symcompile import Scene, render
from symcompile.variant import Variant


@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SYMCOMPILE_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_cache_key_covers_code_compiler_and_flags():
    src = js.kernel_source(Variant())
    cc, flags = jb.compiler(), jb.flags()
    key = jb.cache_key(src, cc, flags)
    assert key == jb.cache_key(src, cc, flags)
    assert key != jb.cache_key(src + "\n", cc, flags)
    assert key != jb.cache_key(src, cc, [*flags, "-march=x86-64"])
    assert key != jb.cache_key(src, [*cc, "-m64"], flags)


def test_changed_front_end_invalidates_committed_source_and_cache(fresh_cache, monkeypatch):
    v = Variant("phong", "hack", 0, "regularized")
    committed = js.committed_path(v).read_text()
    assert js.kernel_source(v) == committed
    path = js.scene_library(v).path
    # a changed front end has another fingerprint: the committed C is not used …
    monkeypatch.setattr(js.store, "fingerprint", lambda kind: "0000000000000000")
    regenerated = js.kernel_source(v)
    assert regenerated != committed and "front end 0000000000000000;" in regenerated
    assert len(list((fresh_cache / "sources" / "scene").glob(f"{v.name}_*.json"))) == 1  # recorded, as all C
    # … and the new C builds a new library under a new key
    new_path = js.scene_library(v).path
    assert new_path != path and new_path.exists() and path.exists()


def test_no_compiler_is_a_clear_error(fresh_cache, monkeypatch):
    monkeypatch.setenv("CC", "/nonexistent/cc-of-nobody")
    with pytest.raises(jb.CompilerError, match="no C compiler found"):
        jb.build("nothing", "/* a source never seen before */ int x;")


def test_compile_errors_carry_command_and_stderr(fresh_cache):
    with pytest.raises(jb.CompilerError) as err:
        jb.build("broken", "this is not C;\n")
    assert err.value.command[0] in " ".join(jb.compiler())
    assert "error" in err.value.stderr
    assert "command:" in str(err.value) and "-O3" in str(err.value)


def test_default_flags_keep_ieee_semantics():
    banned = {"-ffast-math", "-Ofast", "-ffinite-math-only", "-fno-honor-nans", "-funsafe-math-optimizations"}
    assert not banned & set(jb.DEFAULT_FLAGS)


def test_render_uses_committed_kernels_without_sympy():
    code = ("import sys; from symcompile import Scene, render, render_numeric, ledger;"
            "l = ledger(render(Scene(), 32, 32), render_numeric(Scene(), 32, 32));"
            "print(int('sympy' in sys.modules), l.flips)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["0", "0"]


@pytest.mark.parametrize("hand_off", ["in C", "none (the calling thread)"])
def test_threads_give_identical_results(monkeypatch, hand_off, helpers_join):
    from symcompile.runtime import pool

    if hand_off != "in C":  # where native hand-offs are unavailable (not Linux)
        monkeypatch.setattr(pool, "available", lambda: False)
    scene = Scene.preset("mirror")
    size = (301, 219)  # big enough to be shared out between threads; 301 is no multiple of a vector
    one = render(scene, *size, threads=1, with_t=True)
    two = render(scene, *size, threads=2, with_t=True)
    many = render(scene, *size, threads=7, with_t=True)
    bands = [render(scene, 97, 61, spp=4, threads=n).radiance for n in (1, 2)]  # supersampled bands shared
    for other in (two, many):
        assert np.array_equal(one.radiance, other.radiance) and np.array_equal(one.t, other.t)
        assert np.array_equal(one.pcode, other.pcode) and np.array_equal(one.rcode, other.rcode)
    assert np.array_equal(*bands)


def test_out_reuses_the_arrays_of_an_earlier_render():
    first = render(Scene(), 240, 160)
    again = render(Scene.preset("mirror"), 240, 160, out=first)
    assert again.radiance is first.radiance and again.pcode is first.pcode and again.rcode is first.rcode
    fresh = render(Scene.preset("mirror"), 240, 160)
    assert np.array_equal(again.radiance, fresh.radiance) and np.array_equal(again.rcode, fresh.rcode)
    with_t = render(Scene(), 240, 160, with_t=True)
    assert render(Scene(), 240, 160, with_t=True, out=with_t).t is with_t.t


@pytest.mark.parametrize(("kwargs", "message"), [
    (dict(width=241), "out: radiance must be a writable C-contiguous float64 array of shape"),
    (dict(with_t=True), "out: with_t=True needs a Render with t"),
])
def test_out_of_another_shape_is_refused_by_name(kwargs, message):
    earlier = render(Scene(), 240, 160)
    with pytest.raises(ValueError, match=f"^{message}"):
        render(Scene(), **{"width": 240, "height": 160, "out": earlier, **kwargs})
    with pytest.raises(TypeError, match="^out:"):
        render(Scene(), 240, 160, out=earlier.radiance)  # type: ignore[arg-type]


@pytest.mark.parametrize(("kwargs", "name"), [
    (dict(width=0), "width"), (dict(height=-3), "height"), (dict(width=2.5), "width"),
    (dict(threads=0), "threads"), (dict(assembly="cooked"), "assembly"),
])
def test_render_rejects_bad_arguments_by_name(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}:"):
        render(Scene(), **{"width": 8, "height": 8, **kwargs})


def test_render_rejects_non_scenes():
    with pytest.raises(TypeError, match="scene"):
        render({"R": 1.0}, 8, 8)  # type: ignore[arg-type]
    for flag in ("yes", None, 1):  # taken by truthiness before
        with pytest.raises(TypeError, match="^with_t: must be True or False"):
            render(Scene(), 8, 8, with_t=flag)  # type: ignore[arg-type]


@pytest.mark.parametrize("lanes", [4, 8])
def test_vector_build_equals_one_lane_build(monkeypatch, lanes):
    """4 pixels per vector (selects, vany, vector stores), and 8 (two AVX halves, or AVX-512), against one.

    Both use libm's sine (-USYMC_USE_MVEC): libmvec's may differ in the last ulp.
    """
    scene, size = Scene.preset("mirror"), (123, 77)  # 123: each row ends in a partial block
    monkeypatch.setenv("SYMCOMPILE_CFLAGS", f"-USYMC_USE_MVEC -DSYMC_W={lanes}")
    wide = render(scene, *size, threads=1, with_t=True)
    monkeypatch.setenv("SYMCOMPILE_CFLAGS", "-USYMC_USE_MVEC -DSYMC_W=1")
    one = render(scene, *size, threads=1, with_t=True)
    for name in ("radiance", "pcode", "rcode", "t"):
        assert np.array_equal(getattr(wide, name), getattr(one, name)), name


def _assembly(source: str, extra: list[str]) -> str:
    flags = [f for f in jb.flags() if f not in ("-shared", "-fPIC") and not f.startswith("-l")]
    done = subprocess.run([*jb.compiler(), *flags, *extra, "-x", "c", "-S", "-o", "-", "-"],
                          input=source, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_kernels_parse_no_intrinsics_header_and_eight_lanes_compare_by_halves():
    """<immintrin.h> was half a kernel's compile time; GCC compares an 8-lane vector without
    AVX-512 lane by lane (vcomisd and a branch per lane): the emitter compares AVX halves."""
    import sympy as sp

    from symcompile import compile

    x, y = sp.symbols("x y")
    f = compile([x, y], [sp.Piecewise((x * y, x > y), (x - y, sp.Eq(x, 2 * y)), (x + y, True)),
                         sp.Max(x, y), sp.sign(x), sp.Heaviside(y)])
    source = f.source()
    assert "immintrin" not in source.split("__AVX512F__")[0]  # included for AVX-512 only
    asm = _assembly(source, ["-mavx2", "-mno-avx512f", "-DSYMC_W=8"])
    assert re.search(r"\bvcmp\w*pd\b", asm) and "comisd" not in asm
    a, b = np.array([3.0, 2.0, -1.0, 0.0, np.nan]), np.array([1.0, 1.0, 1.0, 0.0, 2.0])
    values = f(a, b)
    np.testing.assert_array_equal(values[0], np.where(a > b, a * b, np.where(a == 2 * b, a - b, a + b)))
    np.testing.assert_array_equal(values[1], np.maximum(a, b))
    np.testing.assert_array_equal(values[2], np.sign(a))
    np.testing.assert_array_equal(values[3], np.heaviside(b, 0.5))


@pytest.mark.parametrize("lanes", [4, 8])
def test_a_select_is_one_blend_per_avx_register(lanes):
    """(m & a) | (~m & b) became three logic operations (vpxor, vpand, vpxor) in GCC's hands; with AVX
    a select is one vblendvpd per 4 lanes (a mask lane is all ones or zero: the same bits)."""
    from symcompile.emit.vector import VECTOR_BASE

    source = "#include <stdint.h>\n" + VECTOR_BASE + (
        "void probe(const vd *x, const vd *y, const vd *a, const vd *b, vd *r) { *r = vsel(vlt(*x, *y), *a, *b); }\n")
    asm = _assembly(source, ["-mavx2", "-mno-avx512f", f"-DSYMC_W={lanes}", "-Wno-psabi"])
    body = asm.split("probe:")[1].split(".cfi_endproc")[0]
    assert len(re.findall(r"\bvblendvpd\b", body)) == lanes // 4
    assert not re.search(r"\bvp?(and|andn|or|xor)p?[sd]?\b", body), body


@pytest.mark.parametrize("lanes", [4, 8])
def test_a_select_onto_zero_is_one_and_per_avx_register(lanes):
    """GCC made vsel(m, a, +0) a compare (vpcmpgtq) and an AND; vkeep is one vandpd per 4 lanes, vdrop one
    vandnpd (FP-domain ANDs: the integer vpand that `m & a` gives cost the depth-2 kernel 2.5 %)."""
    from symcompile.emit.vector import VECTOR_BASE

    source = "#include <stdint.h>\n" + VECTOR_BASE + (
        "void keep(const vd *x, const vd *y, const vd *a, vd *r) { *r = vkeep(vlt(*x, *y), *a); }\n"
        "void drop(const vd *x, const vd *y, const vd *b, vd *r) { *r = vdrop(vlt(*x, *y), *b); }\n")
    asm = _assembly(source, ["-mavx2", "-mno-avx512f", f"-DSYMC_W={lanes}", "-Wno-psabi"])
    for name, op in (("keep", "vandpd"), ("drop", "vandnpd")):
        body = asm.split(f"{name}:")[1].split(".cfi_endproc")[0]
        assert len(re.findall(rf"\b{op}\b", body)) == lanes // 4, body
        assert not re.search(r"\bvblendvpd\b|\bvpcmp|\bvpand", body), body


def test_the_kernels_build_with_clang_too():
    """GCC's AVX builtins (vandpd, vblendvpd, vptest) are GCC's: Clang lacks some (__builtin_ia32_andpd256),
    and the vector base must fall back to plain vector operators there.  Skipped without clang."""
    clang = shutil.which("clang") or shutil.which("clang-14")
    if clang is None:
        pytest.skip("no clang on this machine")
    with tempfile.TemporaryDirectory() as tmp:
        c = Path(tmp) / "k.c"
        c.write_text(js.kernel_source(Variant()))
        for lanes in (4, 8, 1):
            done = subprocess.run([clang, "-O1", "-march=native", "-fsyntax-only", "-Wno-psabi", f"-DSYMC_W={lanes}",
                                   f"-I{sysconfig.get_paths()['include']}", str(c)], capture_output=True, text=True)
            assert done.returncode == 0, done.stderr[-2000:]


def test_a_block_of_byte_codes_is_stored_by_one_shuffle():
    """GCC narrowed int32 -> uint8 lane by lane through general registers (vpextrd, shifts, ors)."""
    from symcompile.emit.vector import VECTOR_BASE

    source = "#include <stdint.h>\n" + VECTOR_BASE + "void probe(uint8_t *d, const vd *c) { vstore_u8(d, *c); }\n"
    asm = _assembly(source, ["-mavx2", "-mno-avx512f", "-DSYMC_W=4"])
    body = asm.split("probe:")[1].split(".cfi_endproc")[0]
    assert "vpshufb" in body and not re.search(r"\bvpextr|\bshl|\bor[lq]?\b", body), body


# --- a verified cache (issue 11): damaged libraries are rebuilt, never loaded ---------------------------
_PROBE_C = ("int symc_run(const double *sc, const double *const *a, const int64_t *s, int64_t nr, int64_t nc, "
            "int64_t r0, int64_t r1, int64_t c0, int64_t c1, void *const *o, int64_t tr, int64_t tc, int64_t *n) "
            "{ ((double *)o[0])[0] = 42.0; return 0; }\n"
            'const char *symc_info(void) { return "{}"; }\n'
            "int symc_point(const char *sc, double *out) { double v; __builtin_memcpy(&v, sc, 8); "
            "out[0] = v * 2; return 0; }\n")
_PROBE = f"""
import numpy as np, symcompile.jit.build as jb
lib = jb.build("probe", {_PROBE_C!r})
out = np.zeros(1)
lib.lib.symc_point(np.array([21.0]).tobytes(), lib.ffi.from_buffer("double[]", out))
print(lib.path, out[0])
"""


def _probe(cache) -> tuple[str, float]:
    done = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True,
                          env={**__import__("os").environ, "SYMCOMPILE_CACHE": str(cache)})
    assert done.returncode == 0, done.stderr
    path, value = done.stdout.split()
    return path, float(value)


@pytest.mark.parametrize("damage", ["truncate", "overwrite", "drop the record"])
def test_a_damaged_cached_library_is_rebuilt_not_loaded(tmp_path, damage):
    from pathlib import Path

    path, value = _probe(tmp_path)
    assert value == 42.0
    lib = Path(path)
    data = lib.read_bytes()
    if damage == "truncate":  # used to crash every later process with SIGBUS
        lib.write_bytes(data[: len(data) // 3])
    elif damage == "overwrite":  # used to give SIGTRAP
        lib.write_bytes(bytes(len(data)))
    else:
        lib.with_name(lib.name + ".json").unlink()
    again, value = _probe(tmp_path)
    assert again == path and value == 42.0  # rebuilt under the same key, and it runs
    assert jb._verified(lib) and len(lib.read_bytes()) == len(data)


_EXTENSION_PROBE_C = """#include <Python.h>
static struct PyModuleDef m = {PyModuleDef_HEAD_INIT, "symc_probe_ext", NULL, -1, NULL};
PyMODINIT_FUNC PyInit_symc_probe_ext(void) { return PyModule_Create(&m); }
"""
_EXTENSION_PROBE = """
import sys
from pathlib import Path
from symcompile.jit import build as jb
print(jb.build_extension("symc_probe_ext", Path(sys.argv[1])).__file__)
"""


def test_a_damaged_extension_module_is_rebuilt_not_loaded(tmp_path):
    """build_extension (the one-state C call) shares the kernels' verified, keyed cache (in new processes:
    a truncated library mapped into a live one would fault it)."""
    from pathlib import Path

    source = tmp_path / "probe.c"
    source.write_text(_EXTENSION_PROBE_C)

    def probe() -> Path:
        done = subprocess.run([sys.executable, "-c", _EXTENSION_PROBE, str(source)], capture_output=True, text=True,
                              env={**__import__("os").environ, "SYMCOMPILE_CACHE": str(tmp_path)})
        assert done.returncode == 0, done.stderr
        return Path(done.stdout.strip())

    lib = probe()
    data = lib.read_bytes()
    lib.write_bytes(data[: len(data) // 3])
    assert not jb._verified(lib)
    assert probe() == lib and jb._verified(lib) and len(lib.read_bytes()) == len(data)


def test_a_read_only_cache_reports_the_damaged_file(tmp_path, monkeypatch):
    """Root can write a read-only folder, so the refusal to delete is simulated (PermissionError)."""
    from pathlib import Path

    path, _ = _probe(tmp_path)
    Path(path).write_bytes(b"\0" * 10)
    real_unlink = Path.unlink

    def refuse(self, missing_ok=False):
        if self.name.startswith("_symc_probe"):
            raise PermissionError(13, "Permission denied", str(self))
        return real_unlink(self, missing_ok=missing_ok)

    monkeypatch.setattr(Path, "unlink", refuse)
    monkeypatch.setenv("SYMCOMPILE_CACHE", str(tmp_path))
    with pytest.raises(jb.CacheError, match="damaged .* cannot be removed .*Permission denied.*SYMCOMPILE_CACHE"):
        jb.build("probe", _PROBE_C)


@pytest.mark.parametrize("setting", ["file", "missing-parent"])
def test_an_unusable_cache_is_a_clear_error(tmp_path, monkeypatch, setting):
    target = tmp_path / "afile"
    target.write_text("not a folder")
    cache = target if setting == "file" else target / "below" / "cache"
    monkeypatch.setenv("SYMCOMPILE_CACHE", str(cache))
    with pytest.raises(jb.CacheError, match="^SYMCOMPILE_CACHE: "):
        jb.build("nothing2", "/* never built before */ int y;")


def test_repeated_renders_reuse_one_thread_pool(helpers_join):
    from symcompile.runtime import pool
    from symcompile.runtime.calls import share

    if not pool.available():
        pytest.skip("native hand-offs are Linux only")
    for threads in (2, 3, 5, 9, 4, 2):
        render(Scene(), 256, 160, threads=threads)
        render(Scene(), 64, 40, threads=threads, spp=4)  # bands shared out on the same helpers
        share(lambda _: None, range(4), threads)
    assert 1 <= len(pool.module().helper_ids()) <= 8  # one pool, grown to the largest request (9 − 1 helpers)


def test_python_work_shared_out_runs_on_the_kernels_helpers_and_reraises_its_error(helpers_join):
    """One thread runtime: supersampled bands (share) run on the native helpers that run kernels."""
    import threading

    from symcompile.runtime import pool
    from symcompile.runtime.calls import share

    if not pool.available():
        pytest.skip("native hand-offs are Linux only")
    where: list[int] = []
    second = threading.Event()

    def item(k: int) -> None:
        where.append(threading.get_native_id())
        if k == 0:
            second.wait(30)  # the first item waits until another thread runs an item (the helper joins)
        else:
            second.set()

    share(item, range(16), 2)
    assert len(where) == 16 and len(set(where)) == 2
    assert set(where) - {threading.get_native_id()} <= set(pool.module().helper_ids())
    done: list[int] = []

    def failing(item: int) -> None:
        if item == 3:
            raise KeyError("item 3")
        done.append(item)

    with pytest.raises(KeyError, match="item 3"):
        share(failing, range(64), 2)
    assert 3 not in done and len(done) < 32  # claims stop after the failure
    # an item that shares out again runs its inner items on its own thread (the pool runs one job)
    inner: list[tuple[int, int]] = []
    share(lambda a: share(lambda b: inner.append((a, b)), range(3), 2), range(4), 2)
    assert sorted(inner) == [(a, b) for a in range(4) for b in range(3)]


def test_sharing_out_from_several_threads_at_once_never_fails(helpers_join):
    """Callers on other Python threads share out while this one asks for ever more helpers."""
    import threading

    from symcompile.runtime.calls import share

    failures: list[str] = []
    done = threading.Event()

    def steady() -> None:
        while not done.is_set():
            try:
                share(lambda _: None, range(4), 2)
            except Exception as err:  # recorded: the test asserts there were none
                failures.append(f"{type(err).__name__}: {err}")

    workers = [threading.Thread(target=steady) for _ in range(2)]
    for w in workers:
        w.start()
    try:
        for threads in range(3, 40):
            share(lambda _: None, range(4), threads)
    finally:
        done.set()
        for w in workers:
            w.join()
    assert failures == []


def test_out_of_another_dtype_or_layout_or_read_only_is_refused_by_name():
    import dataclasses

    earlier = render(Scene(), 64, 48)
    frozen = earlier.rcode.copy()
    frozen.flags.writeable = False
    for bad, name, dtype, why in [(dict(pcode=earlier.pcode.astype(np.int8)), "pcode", "uint8", "dtype int8"),
                                  (dict(rcode=frozen), "rcode", "uint8", "read-only"),
                                  (dict(radiance=np.asfortranarray(earlier.radiance)), "radiance", "float64",
                                   "not C-contiguous")]:
        with pytest.raises(ValueError, match=f"^out: {name} must be a writable C-contiguous {dtype} array"
                                             f" of shape .*, got {why}$"):
            render(Scene(), 64, 48, out=dataclasses.replace(earlier, **bad))


def test_helper_threads_are_placed_off_the_callers_cpu_and_threads_give_the_same_bits(helpers_join):
    """Woken by a caller that had slept, a helper was put on the caller's CPU (a two-thread 256² frame
    then took as long as one thread's): before each hand-off the pool's threads may run anywhere the
    caller may except on the CPU it is on."""
    import os

    if not hasattr(os, "sched_getaffinity"):
        pytest.skip("no CPU affinity on this system (Linux only)")
    cpus = os.sched_getaffinity(0)
    if len(cpus) < 2:
        pytest.skip("one CPU: nothing to place")
    one = render(Scene(), 200, 150, threads=1)
    two = render(Scene(), 200, 150, threads=2)  # 30 000 pixels: two threads, tiles of 1872
    assert np.array_equal(one.radiance, two.radiance) and np.array_equal(one.rcode, two.rcode)
    # the native helpers: placed off the caller's CPU, and left there until the caller moves
    from symcompile.runtime import pool as native_pool

    if native_pool.available():
        for _ in range(5):
            render(Scene(), 200, 150, threads=7)  # six helpers on this machine's CPUs
            for tid in native_pool.module().helper_ids():
                mask = os.sched_getaffinity(tid)
                assert mask == cpus or (mask < cpus and len(cpus - mask) == 1), (tid, mask, cpus)


def test_a_forked_child_renders_on_threads_of_its_own(helpers_join):
    """The pool's threads do not survive fork, and their ids would name the parent's threads."""
    import multiprocessing

    from symcompile.runtime import pool

    if not pool.available():
        pytest.skip("native hand-offs are Linux only")
    render(Scene(), 200, 150, threads=2)
    parents = set(pool.module().helper_ids())
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(1) as workers:
        native_before, native_after, radiance, bands = workers.apply(_render_in_child)
    assert parents and native_before == () and native_after and not parents & set(native_after)
    assert np.array_equal(radiance, render(Scene(), 200, 150, threads=1).radiance)
    assert np.array_equal(bands, render(Scene(), 64, 48, spp=4, threads=1).radiance)


def _render_in_child() -> tuple:
    from symcompile.runtime import pool

    before = pool.module().helper_ids()
    out = render(Scene(), 200, 150, threads=2)
    bands = render(Scene(), 64, 48, spp=4, threads=2)
    return before, pool.module().helper_ids(), out.radiance, bands.radiance


_STATUS_PROBE = """
#include <stdatomic.h>
#include <stdint.h>
#include <time.h>
static _Atomic int calls;
int symc_run(const double *sc, const double *const *a, const int64_t *s, int64_t nr, int64_t nc,
             int64_t r0, int64_t r1, int64_t c0, int64_t c1, void *const *o, int64_t tr, int64_t tc, int64_t *next)
{
    /* the first call (whoever makes it) waits for the second, which fails with status 9 */
    const int k = atomic_fetch_add(&calls, 1);
    struct timespec t0, t;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    if (k == 0)
        do clock_gettime(CLOCK_MONOTONIC, &t);
        while (atomic_load(&calls) < 2 && (t.tv_sec - t0.tv_sec) * 1000000000L + t.tv_nsec - t0.tv_nsec < 2000000000L);
    return k == 1 ? 9 : 0;
}
const char *symc_info(void) { return "{}"; }
int symc_point(const char *sc, double *out) { return 2; }
"""


def test_native_hand_off_reports_a_helpers_failure_and_serves_callers_on_several_threads(helpers_join):
    """A helper's nonzero status is the call's; two Python threads rendering at once each get their
    frame (the hand-off takes one job at a time)."""
    import threading

    from symcompile.runtime import pool

    if not pool.available():
        pytest.skip("native hand-offs are Linux only")
    lib = jb.build("status_probe", _STATUS_PROBE)
    fn = int(lib.ffi.cast("uintptr_t", lib.ffi.addressof(lib.lib, "symc_run")))
    assert pool.module().run(fn, 0, 0, 0, 1, 1, 0, 1, 0, 1, 0, 1, 1, 1)[0] == 9
    with pytest.raises(ValueError, match="helpers must lie in"):
        pool.module().run(fn, 0, 0, 0, 1, 1, 0, 1, 0, 1, 0, 1, 1, -1)
    scenes = [Scene(), Scene.preset("mirror")]
    expected = [render(s, 160, 120, threads=1).radiance for s in scenes]
    got: dict[int, list[bool]] = {0: [], 1: []}

    def frames(k: int) -> None:
        for _ in range(20):
            got[k].append(np.array_equal(render(scenes[k], 160, 120, threads=2).radiance, expected[k]))

    workers = [threading.Thread(target=frames, args=(k,)) for k in (0, 1)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    assert got[0] == [True] * 20 and got[1] == [True] * 20


def test_out_with_aliased_arrays_is_refused():
    import dataclasses

    earlier = render(Scene(), 64, 48)
    aliased = dataclasses.replace(earlier, rcode=earlier.pcode)
    with pytest.raises(ValueError, match="^out: pcode and rcode share memory"):
        render(Scene(), 64, 48, out=aliased)


@pytest.mark.parametrize("spp", [1, 4])
def test_a_window_renders_exactly_its_pixels_of_the_whole_frame(spp):
    scene, (w, h) = Scene.preset("mirror"), (157, 93)
    whole = render(scene, w, h, spp=spp, with_t=True)
    for window in ((0, h, 0, w), (5, 60, 17, 131), (92, 93, 0, 1), (40, 93, 100, 157)):
        part = render(scene, w, h, spp=spp, with_t=True, window=window)
        r0, r1, c0, c1 = window
        for name in ("radiance", "pcode", "rcode", "t"):
            assert np.array_equal(getattr(part, name), getattr(whole, name)[r0:r1, c0:c1]), (window, name)
    with pytest.raises(ValueError, match="^window: rows must satisfy"):
        render(scene, w, h, window=(0, h + 1, 0, w))
    # a float or a bool was truncated (8.99 rendered 8 rows; True as row 1), an infinity overflowed inside
    for bad in ((0, h - 0.01, 0, w), (0, 7.5, 0, w), (True, h, 0, w), (0, h, 0, float("inf")), (0, h, 0), "0h0w"):
        with pytest.raises(ValueError, match="^window: must be four whole numbers"):
            render(scene, w, h, window=bad)
    assert render(scene, w, h, window=tuple(np.int64(v) for v in (1, 3, 2, 9))).radiance.shape == (2, 7, 3)


@pytest.mark.parametrize("variant", [Variant("blinn", "strict", 1), Variant("phong", "strict", 2),
                                     Variant("blinn", "hack", 1), Variant("blinn", "none", 2)])
def test_pruned_kernels_equal_the_plain_ones_bit_for_bit(variant):
    """Work no chamber can use (the spawner's roots in strict mode, the checker's sines) is skipped exactly."""
    from symcompile.derive.chambers import derive_kernel
    from symcompile.emit.scene_kernel import emit_c, optimise
    from symcompile.runtime.frame import render_values

    plain_c = emit_c(optimise(derive_kernel(variant, prune=False)), variant, "plain")
    assert "vsin(" in plain_c and "vsinsign(" not in plain_c
    pruned_c = js.kernel_source(variant)
    assert "vsinsign(" in pruned_c and "vsin(" not in pruned_c.split("int symc_run")[1].split("vsinsign")[0]
    plain = js.scene_library(variant, plain_c)
    scenes = [Scene(), Scene.preset("mirror"), Scene.preset("moire"), Scene(center=(3.0, -2.0), magnify=40.0),
              Scene(Cb=(-0.9, 1.4, 0.5), R2=0.45, lights=(((1, -4, 3), (1, 1, 1)), ((-2, 3, 0.5), (0.4, 0.9, 1))))]
    for scene in scenes:
        values = {**scene.kernel_values()}
        for size in ((131, 77), (64, 64)):
            a = render_values(variant, values, *size, with_t=True, threads=1)
            b = render_values(variant, values, *size, with_t=True, threads=1, library=plain)
            for name in ("radiance", "pcode", "rcode", "t"):
                assert np.array_equal(getattr(a, name), getattr(b, name)), (scene.summary(), size, name)


def test_big_fresh_frames_reuse_dropped_arrays_but_never_live_ones():
    from symcompile.runtime.frame import POOL_MIN_BYTES

    size = 1200  # 1200² × 26 B of outputs: above the pool's threshold
    assert size * size * 26 >= POOL_MIN_BYTES
    first = render(Scene(), size, size)
    second = render(Scene(), size, size)
    assert not np.shares_memory(first.radiance, second.radiance)  # `first` is alive: fresh arrays
    address = second.radiance.__array_interface__["data"][0]
    del first, second
    third = render(Scene.preset("mirror"), size, size)
    assert third.radiance.__array_interface__["data"][0] == address  # the dropped frame's arrays, reused
    expected = render(Scene.preset("mirror"), size, size, threads=1)
    assert np.array_equal(third.radiance, expected.radiance) and np.array_equal(third.rcode, expected.rcode)
    kept = third.pcode  # one array of the frame still held: none of them is handed out again
    del third
    fourth = render(Scene(), size, size)
    assert not np.shares_memory(fourth.pcode, kept)
    assert np.array_equal(kept, expected.pcode)  # the held array was not written to


def test_a_render_on_another_thread_does_not_wait_for_a_supersampled_frames_hand_off(helpers_join):
    """A supersampled frame's bands hold the pool for the whole frame; another Python thread's shared call
    waited on its mutex until the frame was done.  It runs alone instead, with the same bits."""
    import threading

    from symcompile.runtime import pool
    from symcompile.runtime.calls import share

    if not pool.available():
        pytest.skip("native hand-offs are Linux only")
    expected = render(Scene(), 200, 150, threads=1).radiance
    inside, finished, got, waited_out = threading.Event(), threading.Event(), [], []

    def band(k: int) -> None:
        if k == 0:
            inside.set()
            # holds the hand-off until the other thread's render is done; a render that waited for the
            # hand-off instead would keep this band here until the timeout
            waited_out.append(not finished.wait(20))

    holder = threading.Thread(target=share, args=(band, range(4), 2))
    holder.start()
    try:
        assert inside.wait(60) and pool.module().busy()
        got.append(render(Scene(), 200, 150, threads=2).radiance)  # would wait for `finished`: never set
    finally:
        finished.set()
        holder.join()
    assert waited_out == [False] and np.array_equal(got[0], expected) and not pool.module().busy()
