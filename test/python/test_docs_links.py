"""The documentation stands alone: every relative link of README.md, CHANGELOG.rst and docs/ resolves (file and
heading anchor), every `docs/<page>.md` that a source file, script, config or test names exists, and nothing
cites a file outside the repository. No ROS needed."""
import os
import re
import subprocess

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
THIS_FILE = os.path.relpath(os.path.abspath(__file__), ROOT)
DOC_PAGES = ["README.md", "CHANGELOG.rst"] + sorted(
    os.path.join("docs", f) for f in os.listdir(os.path.join(ROOT, "docs")) if f.endswith(".md"))


def repository_text_files():
    """Tracked files (git ls-files) when this is a checkout, else every file outside .git and .build."""
    try:
        out = subprocess.run(["git", "-C", ROOT, "ls-files"], capture_output=True, text=True, check=True).stdout
        files = [f for f in out.splitlines() if os.path.isfile(os.path.join(ROOT, f))]
    except (OSError, subprocess.CalledProcessError):
        files = []
        for d, dirs, names in os.walk(ROOT):
            dirs[:] = [x for x in dirs if x not in (".git", ".build")]
            files += [os.path.relpath(os.path.join(d, n), ROOT) for n in names]
    for f in files:
        try:
            with open(os.path.join(ROOT, f), encoding="utf-8") as fh:
                yield f, fh.read()
        except (UnicodeDecodeError, OSError):
            continue  # images, bags


def heading_anchors(path):
    """GitHub's anchors of a Markdown file's headings: lower case, punctuation but '-' and '_' dropped, spaces
    to '-' (code blocks skipped)."""
    anchors, in_code = set(), False
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("```"):
                in_code = not in_code
            m = None if in_code else re.match(r"^#{1,6}\s+(.*?)\s*$", line)
            if m:
                anchors.add(re.sub(r"[^\w\- ]", "", m.group(1).lower()).replace(" ", "-"))
    return anchors


@pytest.mark.parametrize("page", DOC_PAGES)
def test_relative_links_resolve(page):
    with open(os.path.join(ROOT, page), encoding="utf-8") as f:
        text = f.read()
    broken = []
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if re.match(r"^[a-z]+:", target):
            continue  # http(s), mailto
        path, _, anchor = target.partition("#")
        full = os.path.normpath(os.path.join(ROOT, os.path.dirname(page), path)) if path else os.path.join(ROOT, page)
        if not os.path.exists(full):
            broken.append(target + " (no such file)")
        elif anchor and full.endswith(".md") and anchor not in heading_anchors(full):
            broken.append(target + " (no such heading)")
    assert not broken, "%s: broken links: %s" % (page, ", ".join(broken))


def test_every_cited_docs_page_exists():
    missing = sorted({"%s: %s" % (f, m) for f, text in repository_text_files() if f != THIS_FILE
                      for m in re.findall(r"\bdocs/[A-Za-z0-9_]+\.md\b", text)
                      if not os.path.exists(os.path.join(ROOT, m))})
    assert not missing, "files cite docs pages that do not exist:\n" + "\n".join(missing)


def test_nothing_cites_files_outside_the_repository():
    # Data under ../shared/data is read by tests that skip without it; design notes or paths of the machine
    # that wrote the code are not part of the package.
    outside = re.compile(r"\bDESIGN\.md\b|(?<![\w.])/work/")
    found = sorted("%s: %s" % (f, m.group(0)) for f, text in repository_text_files() if f != THIS_FILE
                   for m in outside.finditer(text))
    assert not found, "citations of files outside the repository:\n" + "\n".join(found)
