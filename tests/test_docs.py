"""The README and docs/ as a newcomer reads them: every file, folder and make command the README
names exists in the repository, every link of docs/ resolves, and the generated tables of docs/
(make docs-tables) are what the code and the bench records give now."""
import os
import re
import subprocess
import sys

import pytest

from conftest import REPO

README = os.path.join(REPO, "README.md")
# a token that names a repository path: a top-level folder of the repository, then more
PATH = re.compile(r"^(?:bench|bin|coupling|docs|foam_cases|postproc|results|scaledem|tests|toolchain|yade_plugin|"
                  r"yade_scripts)(?:/[\w.\-]*)*/?$|^[\w\-]+\.(?:md|py|ini|toml|json|png|sh|txt)$|^Makefile$")


def targets():
    text = open(os.path.join(REPO, "Makefile")).read()
    return set(re.findall(r"^([\w\-]+):", text, flags=re.M))


def named(text):
    """(paths, make targets) named in markdown text: in backticks (also inside a command such as
    `bin/yade -n -x yade_scripts/pipe.py ...`), in indented command lines and in links."""
    paths, makes = set(), set()
    code = re.findall(r"`([^`\n]+)`", text) + [line.strip() for line in text.splitlines() if line.startswith("    ")]
    for span in code:
        words = span.split()
        for k, w in enumerate(words):
            if w == "make" and k + 1 < len(words) and re.fullmatch(r"[\w\-]+", words[k + 1]):
                makes.add(words[k + 1])
            w = w.strip("(),;:")
            if PATH.match(w) and not w.startswith("runs/"):
                paths.add(w)
    for link in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
        if not re.match(r"\w+://", link):
            paths.add(link)
    return paths, makes


def test_every_path_and_command_the_readme_names_exists():
    paths, makes = named(open(README).read())
    assert len(paths) > 20 and {"dtb", "ssv", "test"} <= makes, (paths, makes)   # the scan found the README's names
    missing = sorted(p for p in paths if not os.path.exists(os.path.join(REPO, p)))
    assert not missing, f"the README names files that are not in the repository: {missing}"
    unknown = sorted(makes - targets())
    assert not unknown, f"the README names make targets the Makefile lacks: {unknown}"


def test_the_scan_finds_a_missing_path_and_target():
    paths, makes = named("Run `make nosuch` then `bin/yade -x yade_scripts/gone.py`; see [x](docs/none.md).\n"
                         "    make dtb CASE=II\n")
    assert {"yade_scripts/gone.py", "docs/none.md", "bin/yade"} <= paths and makes == {"nosuch", "dtb"}


@pytest.mark.parametrize("page", sorted(f for f in os.listdir(os.path.join(REPO, "docs")) if f.endswith(".md")))
def test_docs_links_resolve(page):
    text = open(os.path.join(REPO, "docs", page)).read()
    links = [x for x in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text) if not re.match(r"\w+://", x)]
    missing = [x for x in links if not os.path.exists(os.path.normpath(os.path.join(REPO, "docs", x)))]
    assert not missing, f"docs/{page} links to what is not there: {missing}"


def test_generated_tables_are_current():
    """docs/make_tables.py check=1: the limits table from scaledem/study/limits.table(), the ladder from
    bench/acceleration_ladder.json, the tests from their docstrings."""
    p = subprocess.run([sys.executable, os.path.join(REPO, "docs", "make_tables.py"), "check=1"], cwd=REPO,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert p.returncode == 0, p.stdout + "\nrun: make docs-tables"


def test_each_result_folder_says_what_made_it():
    """Each committed result folder has a README naming the command that produced it."""
    folder = os.path.join(REPO, "results")
    for name in sorted(os.listdir(folder)):
        path = os.path.join(folder, name, "README.md")
        assert os.path.exists(path), f"results/{name} has no README.md"
        text = open(path).read()
        assert re.search(r"make \w|bin/yade|python3", text), f"results/{name}/README.md names no command"
