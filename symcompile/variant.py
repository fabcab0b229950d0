"""The compile-time choices of a kernel (no sympy here: the runtime imports it)."""

from __future__ import annotations

import dataclasses

from symcompile.scene import DEPTHS, MODELS, SELFTESTS

ASSEMBLIES = ("regularized", "raw")
# Scenes allow depths 0-2 (docs/scene.md §2); the census of Cell 8 also prices a third bounce.
KERNEL_DEPTHS = (*DEPTHS, 3)


@dataclasses.dataclass(frozen=True)
class Variant:
    """model × selftest × depth × assembly; every other scene number is a runtime symbol."""

    model: str = "blinn"
    selftest: str = "strict"
    depth: int = 1
    assembly: str = "regularized"

    def __post_init__(self) -> None:
        for name, allowed in (("model", MODELS), ("selftest", SELFTESTS),
                              ("depth", KERNEL_DEPTHS), ("assembly", ASSEMBLIES)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name}: must be one of {allowed}, got {getattr(self, name)!r}")

    @property
    def name(self) -> str:
        return f"{self.model}_{self.selftest}_d{self.depth}_{self.assembly}"


def all_variants() -> list[Variant]:
    """Every variant, in a fixed order (the set committed under kernels/)."""
    return [Variant(m, s, d, a) for a in ASSEMBLIES for m in MODELS for s in SELFTESTS for d in DEPTHS]
