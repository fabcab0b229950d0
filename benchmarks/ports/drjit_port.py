"""the scene specification's numeric caster as one fused Dr.Jit wavefront (drjit.llvm, Float64), written for speed.

Every branch is a `dr.select` over all pixels; the whole image is one kernel
that Dr.Jit JIT-compiles with LLVM and runs on all cores.  Written as a
careful Dr.Jit user would, with the traps of PEERS.md in mind:

- every constant is a `Float64` (a Python float in `dr.select` makes float32);
  `check_kernel()` reads the kernel's LLVM IR and refuses any float32;
- `dr.maximum` on Float64 is replaced by a select (it aborts LLVM here);
- the scene's numbers are literals of the trace, so LLVM folds them, and what
  Python can compute once (1/r, r², the eye's offsets) is computed once;
- an integral shininess is a Python float exponent (`dr.power` then multiplies;
  a Float64 exponent would take exp2(log2)); Blinn's highlight is
  ((N·h)²/(h·h))^(shin/2), which needs no square root;
- the trace is frozen (`dr.freeze`): a warm call replays the recorded kernel
  without tracing Python again; `check_kernel()` counts one launch, a cache hit;
- outputs stay in Dr.Jit arrays (its caching allocator hands the last frame's
  memory back: nothing is page-faulted per call); the codes are UInt8 and the
  radiance is scattered into one interleaved (H·W·3) array inside the kernel, so
  that the numpy deliverable is three zero-copy views;
- a timer stops after `dr.sync_thread()` (`dr.eval` is asynchronous).
"""

from __future__ import annotations

import math
import re
import time

import drjit as dr
from drjit.llvm import Array2f64, Array3f64, Bool, Float64, UInt8, UInt32

from benchmarks.ports.scene_arrays import flatten
from symcompile.result import Render
from symcompile.scene import Scene


def F(v: float) -> Float64:
    return Float64(float(v))


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _pos0(x):
    return dr.select(x > 0, x, F(0.0))


class _Scene:
    """The flattened scene with the per-image constants a user would compute once in Python."""

    def __init__(self, scene):
        f = flatten(scene)
        self.f = f
        self.centres = [tuple(float(c) for c in f["centres"][s]) for s in (0, 1)]
        self.radii = [float(r) for r in f["radii"]]
        self.inv_r = [1.0 / r for r in self.radii]
        self.spheres = [0, 1] if f["b_on"] else [0]
        self.lights = [li for li in range(2) if f["lon"][li]]
        shin = float(f["shin"])
        self.shin = shin
        blinn_half = shin / 2
        # Blinn: max(0, N·ĥ)^shin = ((N·h)²/(h·h))^(shin/2) where N·h > 0: no square root, and an
        # even shininess is an integer power (dr.power multiplies for an integral Python float)
        self.blinn_exp = blinn_half if blinn_half == math.floor(blinn_half) else None


def _roots(s: _Scene, o, v, a, inv_a, k: int, o_const: bool):
    """(meets, near, far) of ray o + t v against sphere k; a = v·v and 1/a are shared by the spheres."""
    c, r = s.centres[k], s.radii[k]
    if o_const:  # the eye: o − c and |o − c|² − r² are numbers
        q = [o[i] - c[i] for i in range(3)]
        b = F(q[0]) * v[0] + F(q[1]) * v[1] + F(q[2]) * v[2]
        cc = F(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] - r * r)
    else:
        q = [o[i] - F(c[i]) for i in range(3)]
        b = _dot(q, v)
        cc = _dot(q, q) - F(r * r)
    disc = b * b - a * cc
    meets = disc >= 0
    root = dr.sqrt(dr.select(meets, disc, F(0.0)))
    return meets, (-b - root) * inv_a, (-b + root) * inv_a


def _blocked(s: _Scene, p, w, a2, k: int):
    c, r = s.centres[k], s.radii[k]
    q = [p[i] - F(c[i]) for i in range(3)]
    b2, c2 = _dot(q, w), _dot(q, q) - F(r * r)
    return (b2 * b2 - a2 * c2 >= 0) & (b2 < 0) & (a2 + b2 > 0)


def _nearest(cands):
    """cands: (surface, ok, t) in index order A, B, floor; the first minimum wins (docs/scene.md §3's tie order)."""
    best, surf = F(math.inf), UInt32(3)
    alive = Bool(False)
    for k, ok, t in cands:
        better = ok & (t < best)
        best = dr.select(better, t, best)
        surf = dr.select(better, UInt32(k), surf)
        alive |= ok
    return alive, surf, best


def _shade(s: _Scene, alive, surf, o, v, t, view):
    """Shade the selected surface (surf 0 A, 1 B, 2 floor): colour, code, point, normal."""
    f = s.f
    p = [o[i] + t * v[i] for i in range(3)]
    on = [alive & (surf == k) for k in range(3)]
    n = []
    for i in range(3):
        ni = F(1.0 if i == 2 else 0.0)
        for k in s.spheres:
            ni = dr.select(on[k], (p[i] - F(s.centres[k][i])) * F(s.inv_r[k]), ni)
        n.append(ni)
    positive = ~(dr.sin(F(math.pi) * p[0]) * dr.sin(F(math.pi) * p[1]) < 0)
    base = dr.select(positive, F(0.85), F(0.15))
    alpha = float(f["alpha"])
    albedo = [base * F(1 - alpha), base * F(1 - alpha), base]
    for k in s.spheres:
        albedo = [dr.select(on[k], F(f["albedo"][k][i]), albedo[i]) for i in range(3)]
    colour = [F(f["ambient"][i]) for i in range(3)]
    code = dr.select(alive, surf + 1, UInt32(0))
    kd, ks = F(f["kd"]), F(f["ks"])
    for li in s.lights:
        lp = [float(c) for c in f["lpos"][li]]
        w = [F(lp[i]) - p[i] for i in range(3)]
        a2 = _dot(w, w)
        lit = Bool(alive)
        for k in s.spheres:  # a surface never shadows itself; the floor blocks nothing
            lit &= ~(~on[k] & _blocked(s, p, w, a2, k))
        inv = F(1.0) / dr.sqrt(a2)
        wh = [w[i] * inv for i in range(3)]
        mu = _dot(n, wh)
        if f["phong"]:
            rr = [F(2.0) * mu * n[i] - wh[i] for i in range(3)]
            spec = dr.power(_pos0(_dot(rr, view)), s.shin)
        else:
            h = [wh[i] + view[i] for i in range(3)]
            hn = _dot(n, h)
            if s.blinn_exp is not None:
                spec = dr.select(hn > 0, dr.power(hn * hn / _dot(h, h), s.blinn_exp), F(0.0))
            else:
                spec = dr.power(_pos0(hn / dr.sqrt(_dot(h, h))), s.shin)
        diff = _pos0(mu)
        for i in range(3):
            term = F(f["lcol"][li][i]) * (kd * albedo[i] * diff + ks * spec)
            colour[i] = dr.select(lit, colour[i] + term, colour[i])
        code |= dr.select(lit, UInt32(1 << (2 + li)), UInt32(0))
    code |= dr.select(on[2] & positive, UInt32(16), UInt32(0))
    return colour, code, p, n


def _trace(s: _Scene, size: Float64, width: int, height: int, with_t: bool):
    """The whole render as one lazily traced expression graph; returns its outputs.

    `size` (the pixel size, a Dr.Jit scalar) is the input `dr.freeze` needs to know the backend.
    """
    f = s.f
    n_pix = width * height
    idx = dr.arange(UInt32, n_pix)
    row = idx // width
    x = F(f["cx"]) + (Float64(idx - row * width) + F(0.5 - width / 2)) * size  # docs/scene.md §1's order
    y = F(f["cy"]) - (Float64(row) + F(0.5 - height / 2)) * size
    e = float(f["e"])
    eye = (0.0, 0.0, e)
    v = [x, y, F(-e)]
    a = x * x + y * y + F(e * e)
    inv_a = F(1.0) / a
    cands = []
    for k in s.spheres:
        meets, near, _ = _roots(s, eye, v, a, inv_a, k, o_const=True)
        cands.append((k, meets & (near > 0), near))
    if f["floor_on"]:
        cands.append((2, Bool(True), F(1.0)))
    alive, surf, t = _nearest(cands)
    inv_d = F(1.0) / dr.sqrt(a)  # v̂ = (E − P)/|E − P| = −D/|D| for t > 0
    colour, pcode, p, n = _shade(s, alive, surf, [F(c) for c in eye], v, t, [-c * inv_d for c in v])
    levels = [(alive, surf, colour)]
    rcode, t_refl, t_prim = dr.zeros(UInt32, n_pix), dr.zeros(Float64, n_pix), dr.select(alive, t, F(0.0))
    for level in range(f["depth"]):
        prev_alive, prev_surf = alive, surf
        dn = F(2.0) * _dot(v, n)
        v = [v[i] - dn * n[i] for i in range(3)]
        o = [p[i] + F(f["eps"]) * n[i] for i in range(3)] if f["selftest"] == 1 else p
        a = _dot(v, v)
        inv_a = F(1.0) / a
        cands = []
        for k in s.spheres:
            meets, near, far = _roots(s, o, v, a, inv_a, k, o_const=False)
            ok = prev_alive & meets
            if f["selftest"] == 0:  # strict: the spawner is excluded exactly
                cands.append((k, ok & (near > 0) & (prev_surf != k), near))
            else:
                cands.append((k, ok & ((near > 0) | (far > 0)), dr.select(near > 0, near, far)))
        if f["floor_on"]:
            tf = -o[2] / v[2]
            okf = prev_alive & (v[2] < 0) & (tf > 0)
            if f["selftest"] == 0:
                okf &= prev_surf != 2
            cands.append((2, okf, tf))
        alive, surf, t = _nearest(cands)
        inv_v = F(1.0) / dr.sqrt(a)
        colour, code, p, n = _shade(s, alive, surf, o, v, t, [-c * inv_v for c in v])
        levels.append((alive, surf, colour))
        if level == 0:
            rcode, t_refl = code, dr.select(alive, t, F(0.0))
    radiance = [dr.zeros(Float64, n_pix) for _ in range(3)]
    kr = [F(c) for c in f["kr"]]
    for alive_k, surf_k, colour_k in reversed(levels):
        kr_k = dr.select(surf_k == 0, kr[0], dr.select(surf_k == 1, kr[1], kr[2]))
        radiance = [dr.select(alive_k, colour_k[c] + kr_k * radiance[c], F(0.0)) for c in range(3)]
    # interleaved as numpy's (H, W, 3), by one packet scatter in the same kernel (three scalar
    # scatters to one target would be three kernels, each recomputing the whole trace)
    rgb = dr.empty(Float64, 3 * n_pix)
    dr.scatter(rgb, Array3f64(*radiance), idx)
    out = {"rgb": rgb, "pcode": UInt8(pcode), "rcode": UInt8(rcode)}
    if with_t:
        tv = dr.empty(Float64, 2 * n_pix)
        dr.scatter(tv, Array2f64(t_prim, t_refl), idx)
        out["t"] = tv
    return out


class DrJitRenderer:
    """One scene; a frozen trace per (size, with_t), replayed on warm calls.

    `render()` returns a numpy `Render`; with `numpy_outputs_timed=False` its
    `seconds` end at `dr.sync_thread()`, before the (zero-copy) views are taken.
    """

    def __init__(self, scene: Scene):
        self.scene = scene
        self._s = _Scene(scene)
        self._frozen = dr.freeze(lambda size, width, height, with_t: _trace(self._s, size, width, height, with_t))
        self._last: dict | None = None

    def _pixel_size(self, width: int, height: int) -> float:
        return 2.0 * float(self._s.f["half"]) / min(width, height)

    def frame(self, width: int, height: int, with_t: bool = False) -> tuple[dict, float]:
        """The Dr.Jit outputs of one frame and the seconds to `dr.sync_thread()`."""
        self._last = None  # the last frame's arrays go back to Dr.Jit's allocator for this one
        start = time.perf_counter()
        out = self._frozen(Float64(self._pixel_size(width, height)), width, height, with_t)
        dr.eval(out)
        dr.sync_thread()
        seconds = time.perf_counter() - start
        self._last = out
        return out, seconds

    def render(self, scene, width: int, height: int, numpy_outputs_timed: bool = True,
               with_t: bool = False) -> Render:
        if scene != self.scene:
            raise ValueError("scene: a DrJitRenderer renders the scene it was made for")
        start = time.perf_counter()
        out, synced = self.frame(width, height, with_t)
        rad = out["rgb"].numpy().reshape(height, width, 3)
        pc = out["pcode"].numpy().reshape(height, width)
        rc = out["rcode"].numpy().reshape(height, width)
        tv = out["t"].numpy().reshape(height, width, 2) if with_t else None
        seconds = time.perf_counter() - start if numpy_outputs_timed else synced
        return Render(rad, pc, rc, tv, "drjit", seconds)

    def check_kernel(self, width: int, height: int) -> dict:
        """What one warm call does: kernels launched, cache hits, whether it replayed the frozen recording
        (no tracing), and whether any float32 value is in the kernel."""
        with dr.scoped_set_flag(dr.JitFlag.KernelHistory, True):  # the flags are part of a recording's key
            for _ in range(2):  # warm: traced, compiled, recorded (a frozen function may record twice)
                self.frame(width, height)
            recordings = self._frozen.n_recordings
            dr.kernel_history_clear()
            self.frame(width, height)
            history = [k for k in dr.kernel_history() if k["type"] == dr.KernelType.JIT]
            replayed = self._frozen.n_recordings == recordings
        with dr.scoped_set_flag(dr.JitFlag.KernelHistory, True), dr.scoped_set_flag(dr.JitFlag.KernelFreezing,
                                                                                    False):
            dr.kernel_history_clear()  # the same trace unfrozen, to read its IR
            out = _trace(self._s, Float64(self._pixel_size(width, height)), width, height, False)
            dr.eval(out)
            dr.sync_thread()
            ir = [k.get("ir") for k in dr.kernel_history() if k["type"] == dr.KernelType.JIT]
        ir_text = "".join(t.getvalue() if hasattr(t, "getvalue") else str(t or "") for t in ir)  # a StringIO
        if not ir_text:
            raise RuntimeError("Dr.Jit's kernel history holds no IR: cannot check the kernel for float32")
        return {"launches": len(history), "replayed": replayed,
                "cache_hits": sum(int(k.get("cache_hit", 0)) for k in history),
                "operations": [int(k.get("operation_count", 0)) for k in history],
                "float32_in_ir": bool(re.search(r"\b(float|half)\b", ir_text))}
