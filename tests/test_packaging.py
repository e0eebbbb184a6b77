"""What the installed package carries: the pages its docstrings and messages cite, and their
figures. CI runs the suite against the built wheel in a virtualenv without Rust, so a page or
figure left out of the wheel fails here, not in a user's hands."""

import pathlib
import re
import subprocess
import sys

import shallowsph as ss

PACKAGE = pathlib.Path(ss.__file__).resolve().parent


def _cited_pages():
    """Every docs/NAME.md named in the package's Python sources and its compiled core."""
    cited = set()
    for source in PACKAGE.glob("*.py*"):
        text = source.read_text(encoding="utf-8")
        cited.update(re.findall(r"docs/([a-z0-9_-]+)\.md", text))
    core = next(PACKAGE.glob("_core*.so"), None) or next(PACKAGE.glob("_core*.pyd"))
    cited.update(m.decode() for m in re.findall(rb"docs/([a-z0-9_-]+)\.md", core.read_bytes()))
    return cited


def test_every_page_the_package_cites_is_installed_with_it():
    pages = ss.documentation()
    cited = _cited_pages()
    assert len(cited) >= 5, cited  # the search itself works
    missing = sorted(cited - set(pages))
    assert not missing, f"cited but not installed: {missing}"
    for path in pages.values():
        assert path.is_file() and path.parent == PACKAGE / "docs"


def test_every_figure_and_link_of_the_installed_pages_resolves():
    """Links stay inside docs/ (the repository's README or examples/ are not installed)."""
    checked = 0
    for name, page in ss.documentation().items():
        text = page.read_text(encoding="utf-8")
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
            if re.match(r"[a-z]+:", target):
                continue  # a URL
            assert (page.parent / target).resolve().is_relative_to(page.parent), (name, target)
            assert (page.parent / target).exists(), f"docs/{name}.md links to missing {target}"
            checked += 1
    assert checked >= 10


def test_the_cli_lists_the_pages_and_prints_one_path():
    run = lambda *a: subprocess.run([sys.executable, "-m", "shallowsph", "docs", *a],
                                    capture_output=True, text=True, timeout=60)
    listing = run()
    assert listing.returncode == 0
    assert "coast" in listing.stdout and "scheme" in listing.stdout
    one = run("coast")
    assert one.returncode == 0 and pathlib.Path(one.stdout.strip()) == ss.documentation()["coast"]
    wrong = run("no-such-page")
    assert wrong.returncode == 2 and "the pages are" in wrong.stderr
