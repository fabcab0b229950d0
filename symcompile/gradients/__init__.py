"""Derivatives of the rendered image with respect to scene parameters, and inverse rendering.

`names` (which parameters), `kernel`/`derivation` (the compiled derivative kernels: sympy only when the
C is not cached), `render` (`render(..., grad=…)`: the interior term, and at spp > 1 the average of
the strata plus `boundary`'s term), `fit` (Gauss–Newton with the compiled Jacobian).
"""
