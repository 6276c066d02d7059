"""The README is a short user's guide that names every executable, and no link in it or in
docs/ points at nothing."""

from __future__ import annotations

import re

import pytest

from cyborg_test_common import ROOT

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\]\((?![a-z]+:|#)([^)\s]+)\)")


def test_the_readme_is_under_200_lines():
    assert len((ROOT / "README.md").read_text().splitlines()) < 200


def test_the_readme_names_every_executable():
    readme = (ROOT / "README.md").read_text()
    for setup in sorted((ROOT / "src").glob("*/setup.py")):
        for exe in re.findall(r"['\"](\w+)\s*=\s*[\w.]+:\w+['\"]", setup.read_text()):
            assert f"`{exe}`" in readme, f"{exe} ({setup.parent.name}) is not in the README"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_relative_link_resolves(page):
    missing = [
        link
        for link in LINK.findall(page.read_text())
        if not (page.parent / link.split("#")[0]).exists()
    ]
    assert not missing, f"{page.name} links to what is not there: {missing}"


def test_every_package_has_the_changelogs_newest_version_and_a_readme():
    releases = re.findall(
        r"^## \[(\d+\.\d+\.\d+)\] - \d{4}-\d\d-\d\d$", (ROOT / "CHANGELOG.md").read_text(), re.M
    )
    assert releases, "CHANGELOG.md names no release"
    newest = releases[0]
    for package in sorted((ROOT / "src").glob("*/package.xml")):
        folder = package.parent
        assert f"<version>{newest}</version>" in package.read_text(), folder.name
        setup = folder / "setup.py"
        assert not setup.exists() or f'version="{newest}"' in setup.read_text(), folder.name
        assert (folder / "README.md").exists(), folder.name
