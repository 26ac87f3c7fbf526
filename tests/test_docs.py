"""The docs agree with the code: the generated blocks are current, every link resolves, the
README fits on one screen, and nothing in code, tests or docs tells the project's history or
cites a file outside the repository."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = sorted(
    [ROOT / "README.md", *(ROOT / "docs").glob("*.md"), *(ROOT / "models").glob("*/README.md")]
    + [ROOT / "studies" / "README.md"]
    + list((ROOT / "huauv_mj").rglob("README.md"))
)
README_LINES = 80


def _docs_script():
    spec = importlib.util.spec_from_file_location("docs_script", ROOT / "scripts" / "docs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize(
    "name", ["cli", "observation", "profile", "profile_headline", "meshes", "bench", "surface"]
)
def test_the_blocks_made_from_code_are_current(name):
    docs = _docs_script()
    page = (ROOT / docs.PAGES[name]).read_text()
    fresh = getattr(docs, name)()
    assert docs.block(page, name) == fresh, f"run scripts/docs.py: {name} is stale"


def test_the_docs_script_finds_a_stale_block_and_rewrites_it(tmp_path):
    docs = _docs_script()
    text = "a\n<!-- generated: x -->\nold\n<!-- end: x -->\nb\n"
    assert docs.block(text, "x") == "old\n"
    assert docs.replace(text, "x", "new\n") == text.replace("old", "new")
    with pytest.raises(ValueError, match="no block 'y'"):
        docs.block(text, "y")


def test_the_headline_is_robust_backsteppings_rows_of_the_claims_table(tmp_path):
    docs = _docs_script()
    claims = tmp_path / "claims.md"
    claims.write_text(docs.block((ROOT / "docs" / "results.md").read_text(), "claims"))
    readme = (ROOT / "README.md").read_text()
    assert docs.block(readme, "headline") == docs.headline(claims)


def test_the_readme_fits_on_one_screen():
    lines = (ROOT / "README.md").read_text().splitlines()
    assert len(lines) <= README_LINES, f"README.md has {len(lines)} lines"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(page):
    text = page.read_text()
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if re.match(r"[a-z]+://", target) or target.startswith("#"):
            continue
        path = (page.parent / target.split("#", 1)[0]).resolve()
        assert path.exists(), f"{page.relative_to(ROOT)} links to missing {target}"


def _project_texts():
    for top in ("huauv_mj", "controllers", "tests", "scripts", "studies", "docs", "models", ".ci"):
        for path in sorted((ROOT / top).rglob("*")):
            if path.is_file() and path.suffix in (".py", ".md", ".xml", ".c", ".h", ".sh", ""):
                if "__pycache__" not in path.parts:
                    yield path
    yield ROOT / "README.md"
    yield ROOT / "pyproject.toml"


HISTORY = re.compile(r"\b(issue|session|stop) \d+\b|previous landing|the previous session",
                     re.IGNORECASE)  # fmt: skip


def test_nothing_tells_the_projects_history():
    hits = []
    for path in _project_texts():
        if path == Path(__file__).resolve():
            continue
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            if HISTORY.search(line):
                hits.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert hits == []


def test_nothing_cites_a_file_outside_the_repository():
    hits = []
    for path in _project_texts():
        if path.name in ("paper-reading.md", Path(__file__).name):
            continue  # the reading says where the paper's own text lies
        text = path.read_text(errors="replace")
        for n, line in enumerate(text.splitlines(), 1):
            if "../shared" in line or re.search(r"(?<![-\w])READING\.md", line):
                hits.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert hits == []


def test_the_docs_stretch_of_control_periods_is_the_codes():
    """The batch's stretch (control periods a mujoco.batch call steps) is REF_MAX."""
    from huauv_mj.sim.control_loop import REF_MAX

    said = [int(n) for page in PAGES
            for n in re.findall(r"up to (\d+) control periods", page.read_text())]  # fmt: skip
    assert len(said) >= 3 and set(said) == {REF_MAX}


MEASURED = re.compile(
    r"\b\d[\d ,]*(?:\.\d+)?\s*(?:µs|ms|ns|s|x|×|%|steps/s|GB|MB|GiB|MiB|seconds?|minutes?"
    r"|min|hours?|times)(?![\w-])"
)


def test_the_performance_pages_figures_all_come_from_its_generated_tables():
    """docs/performance.md gives no measured figure of its own: outside its generated
    blocks (which scripts/docs.py --check regenerates) no number carries a unit of time,
    a ratio or a share."""
    text = (ROOT / "docs" / "performance.md").read_text()
    prose = re.sub(r"<!-- generated: (\w+) -->\n.*?<!-- end: \1 -->", "", text, flags=re.S)
    assert prose != text, "the page has no generated block"
    hits = [line.strip() for line in prose.splitlines() if MEASURED.search(line)]
    assert hits == []
    assert MEASURED.search("took 70.3 µs a call") and MEASURED.search("at 1.36x")
    assert MEASURED.search("in 35 seconds") and MEASURED.search("3 times faster")


def test_the_layout_page_names_every_module():
    """docs/index.md's tree names every module of each package on that package's own lines
    (a module added and left out of the map fails here)."""
    text = (ROOT / "docs" / "index.md").read_text()
    tree = text[text.index("controllers/   ") : text.index("tests/         ")]
    sections: dict[str, set[str]] = {}
    name = None
    for line in tree.splitlines():
        head = re.match(r"\s*([a-z_]+)/\s", line)
        if head and not line.startswith("               "):
            name = head.group(1)
        if name:
            sections.setdefault(name, set()).update(re.findall(r"[a-z_]+", line))
    missing = []
    folders = [ROOT / "controllers"] + sorted(
        p for p in (ROOT / "huauv_mj").iterdir() if p.is_dir() and p.name != "__pycache__"
    )
    for folder in folders:
        words = sections.get(folder.name, set())
        for path in sorted(folder.glob("*.py")):
            if path.stem not in ("__init__", "__main__") and path.stem not in words:
                missing.append(str(path.relative_to(ROOT)))
    assert missing == [] and len(sections) >= len(folders)
