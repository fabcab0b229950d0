"""The compile-time choices of a kernel (no sympy here: the runtime imports it)."""

from __future__ import annotations

import dataclasses

from symcompile.scene import DEPTHS, MODELS, SELFTESTS

ASSEMBLIES = ("regularized", "raw")
# None: the point sample of docs/scene.md §4; "box": the checker averaged over the footprint (§13)
FILTERS = (None, "box")
# Scenes allow depths 0-2 (docs/scene.md §2); the census of Cell 8 also prices a third bounce.
KERNEL_DEPTHS = (*DEPTHS, 3)


@dataclasses.dataclass(frozen=True)
class Variant:
    """model × selftest × depth × assembly × filter; every other scene number is a runtime symbol."""

    model: str = "blinn"
    selftest: str = "strict"
    depth: int = 1
    assembly: str = "regularized"
    filter: str | None = None

    def __post_init__(self) -> None:
        for name, allowed in (("model", MODELS), ("selftest", SELFTESTS),
                              ("depth", KERNEL_DEPTHS), ("assembly", ASSEMBLIES),
                              ("filter", FILTERS)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name}: must be one of {allowed}, got {getattr(self, name)!r}")
        if self.filter is not None and self.assembly != "regularized":
            # raw exists to show docs/scene.md §8's NaNs; the footprint's would only add to them
            raise ValueError(f"filter: {self.filter!r} needs the regularized assembly, got {self.assembly!r}")

    @property
    def name(self) -> str:
        name = f"{self.model}_{self.selftest}_d{self.depth}_{self.assembly}"
        return name if self.filter is None else f"{name}_{self.filter}"


def check_filter(value: object, assembly: str = "regularized") -> str | None:
    """`filter=` of a render: None (the point sample) or "box" (docs/scene.md §13), regularized only."""
    if value is not None and not (isinstance(value, str) and value in FILTERS):
        raise ValueError(f"filter: must be None (the point sample) or 'box' (the checker's average over the "
                         f"sample's footprint, docs/scene.md §13), got {value!r:.40}")
    if value is not None and assembly != "regularized":
        raise ValueError(f"filter: {value!r} needs assembly='regularized' (the raw assembly exists to show "
                         f"docs/scene.md §8's NaNs), got assembly={assembly!r}")
    return value  # type: ignore[return-value]


def all_variants() -> list[Variant]:
    """Every variant, in a fixed order (the set committed under kernels/): the point-sampled ones, then
    the box-filtered ones (regularized only)."""
    point = [Variant(m, s, d, a) for a in ASSEMBLIES for m in MODELS for s in SELFTESTS for d in DEPTHS]
    box = [Variant(m, s, d, "regularized", "box") for m in MODELS for s in SELFTESTS for d in DEPTHS]
    return point + box
