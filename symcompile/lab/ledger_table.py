"""The two-number ledger for every variant on `chapter4` and `mirror`."""

from __future__ import annotations

import itertools
from pathlib import Path

from symcompile import Scene, ledger, render, render_numeric
from symcompile.lab.common import Result

DEFAULT_SIZE = 256


def run(out: Path, size: int = DEFAULT_SIZE) -> Result:
    rows, numbers = [], {}
    for preset, model, selftest, depth in itertools.product(
            ("chapter4", "mirror"), ("blinn", "phong"), ("strict", "hack", "none"), (0, 1, 2)):
        scene = Scene.preset(preset).replace(model=model, selftest=selftest, depth=depth)
        led = ledger(render(scene, size, size), render_numeric(scene, size, size))
        key = f"{preset}/{model}/{selftest}/d{depth}"
        numbers[key] = {"interior_max": led.interior_max, "flips": led.flips}
        rows.append([preset, model, selftest, depth, led.interior_max, led.flips])
    worst = max(v["interior_max"] for k, v in numbers.items() if "/none/" not in k)
    findings = [f"Over strict and hack, the worst interior max |ΔI| at {size}² is {worst:.2e}; "
                "selftest none shows its acne as flips (and, at depth 2, in the unrecorded second level)."]
    headers = ["scene", "model", "selftest", "depth", "interior max ΔI", "flips"]
    return Result("ledger", f"The ledger, every variant ({size}²)", headers, rows, numbers, [], findings)
