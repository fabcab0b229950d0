"""The docs agree with the code where the code defines what they state (docs that match the code)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from symcompile import scene

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def _slug(heading: str) -> str:
    """GitHub's anchor of a Markdown heading."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def _prose(page: Path) -> str:
    return re.sub(r"```.*?```", "", page.read_text(), flags=re.S)


@pytest.mark.parametrize("page", PAGES, ids=[p.name for p in PAGES])
def test_every_relative_link_resolves(page):
    for target in re.findall(r"\]\(([^)\s]+)\)", _prose(page)):
        if target.startswith(("http://", "https://")):
            continue
        path, _, anchor = target.partition("#")
        file = (page.parent / path).resolve() if path else page
        assert file.exists(), f"{page.name}: {target} does not exist"
        if anchor and file.suffix == ".md":
            anchors = {_slug(line.lstrip("#")) for line in file.read_text().splitlines() if line.startswith("#")}
            assert anchor in anchors, f"{page.name}: {target}: no such heading"


def test_the_readme_is_short():
    assert len((ROOT / "README.md").read_text().splitlines()) <= 250


def test_scene_md_has_the_sections_errors_cite():
    numbers = [int(n) for n in re.findall(r"^## (\d+)\. ", (ROOT / "docs" / "scene.md").read_text(), flags=re.M)]
    assert numbers == list(range(1, 14))


def test_scene_md_states_the_working_range_the_scene_enforces():
    text = (ROOT / "docs" / "scene.md").read_text()
    table = text.split("**The working range.**", 1)[1].split("\n\n", 2)[1]
    stated: dict[str, str] = {}
    for row in table.splitlines()[2:]:
        names, interval = (cell.strip() for cell in row.strip("|").split("|"))
        for name in re.findall(r"`(\w+)`", names):
            stated[name] = interval.strip("`")
        if "colour" in names:
            stated["colour"] = interval.strip("`")
        if "position" in names:
            stated["position"] = interval

    def parsed(text: str) -> tuple[float, float, bool]:
        """`[a, b]` or `(a, b]` as (a, b, low end open)."""
        low, high = (float(v) for v in text[1:-1].split(","))
        assert text[-1] == "]", text
        return low, high, text[0] == "("

    for name, (low, high, low_open) in scene.SCALAR_RANGE.items():
        assert parsed(stated[name]) == (low, high, low_open), name
    assert parsed(stated["colour"]) == (0.0, scene.MAX_COLOUR, False)
    assert float(re.search(r"at most `([^`]+)`", stated["position"]).group(1)) == scene.MAX_COORDINATE


def test_compile_md_lists_every_function_compile_accepts():
    from symcompile.mathfunctions import supported_names

    text = (ROOT / "docs" / "compile.md").read_text()
    section = text.split("## Supported functions", 1)[1].split("\n## ", 1)[0]
    names = set(supported_names())
    missing = sorted(n for n in names if f"`{n}`" not in section)
    assert not missing, f"docs/compile.md does not list {missing}"


def test_every_error_the_readme_quotes_is_what_the_command_prints(capsys):
    """The README quoted `R2: sphere B radius must be > 0`, which no version printed (issue 28 item 11)."""
    from symcompile.cli import main

    quoted = [m for m in re.findall(r"`symcompile: error: ([^`]+)`", (ROOT / "README.md").read_text()) if "<" not in m]
    assert quoted
    for message in quoted:
        name, _, rest = message.partition(": ")
        value = rest.rsplit("got ", 1)[-1]
        assert main(["render", "--set", f"{name}={value}", "-o", "unused.png"]) == 1
        assert capsys.readouterr().err == f"symcompile: error: {message}\n"


def test_no_page_cites_a_file_outside_the_repository():
    """Errors, help texts and pages cited the contract by a file no user of the repository has."""
    cited = "SPEC" + " §"  # not spelt out here, so that this file passes its own test
    for path in [*ROOT.glob("*.md"), *(ROOT / "docs").glob("*.md"), *(ROOT / "symcompile").rglob("*.py"),
                 *(ROOT / "tests").glob("*.py"), *(ROOT / "notebooks").glob("*.ipynb")]:
        assert cited not in path.read_text(), path


def test_architecture_md_names_every_package_and_the_layers_the_contract_checks():
    """docs/architecture.md is the map: every folder of the package is on it, and its layers are the
    import contract's, in the same order."""
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+

    page = (ROOT / "docs" / "architecture.md").read_text()
    for folder in sorted(p.name for p in (ROOT / "symcompile").iterdir() if (p / "__init__.py").exists()):
        assert f"`{folder}/" in page, folder
    layers = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"][0]["layers"]
    drawn = page.split("## Imports run one way", 1)[1].split("```", 2)[1].strip().splitlines()
    assert drawn == [layer.replace("symcompile.", "") for layer in layers]
