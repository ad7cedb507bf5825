#!/usr/bin/env python3
"""Every relative link and image in the README and the manual resolves: the file exists and,
for a `#fragment` into a Markdown file, a heading there has that anchor (GitHub's and mdBook's
rule: lower case, punctuation dropped, spaces to hyphens). Prints each broken one; exit 1 if any."""
import pathlib
import re
import sys

root = pathlib.Path(__file__).resolve().parent.parent
files = [root / "README.md", root / "python" / "README.md", *sorted((root / "docs").rglob("*.md"))]
link = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
fence = re.compile(r"^(```|~~~)")


def anchors(path):
    out, in_fence = set(), False
    for line in path.read_text(encoding="utf-8").splitlines():
        if fence.match(line):
            in_fence = not in_fence
        elif not in_fence and line.startswith("#"):
            text = line.lstrip("#").strip().lower()
            text = re.sub(r"[`*_]", "", text)
            text = re.sub(r"[^\w\- ]", "", text)
            out.add(text.replace(" ", "-"))
    return out


bad = []
for f in files:
    if not f.exists():
        continue
    in_fence = False
    for n, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1):
        if fence.match(line):
            in_fence = not in_fence
            continue
        if in_fence:
            continue
        for target in link.findall(line):
            if re.match(r"^[a-z]+:", target):
                continue  # an URL: not checked (no network in CI)
            path, _, frag = target.partition("#")
            dest = (f.parent / path).resolve() if path else f
            where = f"{f.relative_to(root)}:{n}: {target}"
            if not dest.exists():
                bad.append(f"{where}: no such file")
            elif frag and dest.suffix == ".md" and frag not in anchors(dest):
                bad.append(f"{where}: no heading with anchor #{frag} in {dest.relative_to(root)}")
for b in bad:
    print(b)
print(f"links: {len(bad)} broken in {len(files)} files")
sys.exit(1 if bad else 0)
