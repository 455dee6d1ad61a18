#!/usr/bin/env python3
"""Every number of an earlier README.md (or docs/) still appears in README.md or docs/.

When documentation moves between pages, a measured number must not get lost on the way.
  tools/check-docs-numbers.py REV        # numbers of README.md and docs/**/*.md at git REV
Compares the sets of numbers (and, as information, how often each occurs); exit 1 when a
number of REV appears nowhere in the working tree's README.md and docs/.
"""
import collections
import glob
import os
import re
import subprocess
import sys

NUMBER = re.compile(r"(?<![\w.])\d+(?:[.,]\d+)*")


def Numbers(text):
    return collections.Counter(m.group(0).rstrip(".,") for m in NUMBER.finditer(text))


def Git(root, *args):
    return subprocess.run(["git", "-C", root, *args], check=True, capture_output=True, text=True).stdout


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    rev = sys.argv[1]
    root = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
    old_files = [f for f in Git(root, "ls-tree", "-r", "--name-only", rev).split("\n")
                 if f == "README.md" or (f.startswith("docs/") and f.endswith(".md"))]
    old = collections.Counter()
    for f in old_files:
        old += Numbers(Git(root, "show", f"{rev}:{f}"))
    new_files = [os.path.join(root, "README.md")] + glob.glob(os.path.join(root, "docs", "**", "*.md"), recursive=True)
    new = collections.Counter()
    for f in new_files:
        with open(f, encoding="utf-8") as handle:
            new += Numbers(handle.read())
    missing = sorted(n for n in old if n not in new)
    fewer = sorted(n for n in old if n in new and new[n] < old[n])
    print(f"{rev}: {len(old)} distinct numbers ({sum(old.values())} occurrences) in {', '.join(old_files)}")
    print(f"now: {len(new)} distinct numbers ({sum(new.values())} occurrences) in {len(new_files)} files")
    if fewer:
        print("occurring fewer times now (check they were duplicates): "
              + ", ".join(f"{n} ({old[n]} -> {new[n]})" for n in fewer))
    if missing:
        print("MISSING now: " + ", ".join(missing))
        return 1
    print("every number is still there")
    return 0


if __name__ == "__main__":
    sys.exit(main())
