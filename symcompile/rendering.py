"""`render()`, the one entry point of both compiled renders: the plain one (`runtime/frame.py`) and,
with `grad=`, the one with derivatives (`gradients/render.py`).  It sits above both so that neither
imports the other."""

from __future__ import annotations

from symcompile.result import Render
from symcompile.runtime.frame import render_values, variant_of
from symcompile.scene import Scene
from symcompile.variant import check_filter


def render(scene: Scene, width: int = 256, height: int = 256, *, assembly: str = "regularized",
           threads: int | None = None, spp: int = 1, with_t: bool = False, out: Render | None = None,
           window: tuple[int, int, int, int] | None = None, grad: object = None,
           filter: str | None = None) -> Render:
    """Render `scene` with the compiled kernel of its variant (built on first use).

    `spp` > 1 averages a k×k stratified grid of samples in each pixel (spp = k²);
    codes and `t` are then those of the stratum at the pixel centre.  `with_t`
    also returns the rays' parameters t, t' (`Render.t`; None otherwise).
    `out`, an earlier Render of the same size (and with_t), has its arrays
    overwritten and shared by the result, as numpy's `out=`: repeated frames
    then skip allocating and first-touching fresh memory.  `window`
    (row0, row1, col0, col1) renders only those pixels of the frame.
    `grad` (parameter names, see `Scene.parameter_names()`) also returns
    d radiance / d parameter in `Render.grad` (docs/gradients.md).  `filter="box"` averages the
    floor's checker over each sample's footprint (docs/scene.md §13); None is the point sample.
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"scene: must be a symcompile.Scene, got {type(scene).__name__}")
    check_filter(filter, assembly)
    if grad is not None:
        if filter is not None:
            raise ValueError("filter: render(grad=...) needs filter=None: the box filter's derivatives are "
                             "not derived (docs/scene.md §13)")
        if window is not None or assembly != "regularized":
            raise ValueError("grad: needs the whole frame (no window) and the regularized assembly")
        from symcompile.gradients.render import render_gradient  # its kernels' module loads on first use

        return render_gradient(scene, width, height, grad, spp=spp, threads=threads, with_t=with_t, out=out)
    return render_values(variant_of(scene, assembly, filter), None, width, height,
                         threads, spp, with_t, out, window, scene=scene)
