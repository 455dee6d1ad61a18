#!/usr/bin/env python3
"""Tests of tools/check-docs.py: it accepts a correct page set and names every planted mistake.

  check_docs_test.py CHECKER POINTGUARD DATA_DIR
data/docs_good must pass; data/docs_bad must fail with exactly the problems listed here.
"""
import subprocess
import sys

EXPECTED_BAD = [
    "README.md:3: broken link 'docs/missing.md'",
    "README.md:3: broken link 'docs/page.md#no-such-heading': no heading with id 'no-such-heading'",
    "README.md:4: broken link 'docs/missing.png'",
    "README.md:6: unknown subcommand 'scenaro'",
    "README.md:6: unknown option --no-such-option of `pointguard scenario`",
    "README.md:7: 'docs/missing-script.sh' is not a file or folder of the repository",
    "README.md:10: unknown option --no-such-flag of `pointguard run`",
    "README.md:16: unknown option --bogus-demo-flag of `pointguard demo`",
    "docs/page.md:5: broken link '../README.md#absent': no heading with id 'absent'",
]


def Run(checker, pointguard, root):
    done = subprocess.run([sys.executable, checker, "--root", root, "--pointguard", pointguard],
                          capture_output=True, text=True, timeout=300)
    return done.returncode, done.stdout.splitlines(), done.stderr


def main():
    checker, pointguard, data = sys.argv[1:4]
    failures = []

    code, lines, err = Run(checker, pointguard, f"{data}/docs_good")
    if code != 0:
        failures.append(f"docs_good: expected exit 0, got {code}:\n  " + "\n  ".join(lines) + "\n" + err)

    code, lines, err = Run(checker, pointguard, f"{data}/docs_bad")
    if code != 1:
        failures.append(f"docs_bad: expected exit 1, got {code}\n{err}")
    for expected in EXPECTED_BAD:
        if not any(line.startswith(expected) for line in lines):
            failures.append(f"docs_bad: expected a line starting with: {expected}")
    unexpected = [l for l in lines if not any(l.startswith(e) for e in EXPECTED_BAD)]
    if unexpected or len(lines) != len(EXPECTED_BAD):
        failures.append(f"docs_bad: expected exactly {len(EXPECTED_BAD)} problems, got {len(lines)}; "
                        f"unexpected: {unexpected}")

    for failure in failures:
        print("FAIL " + failure)
    if not failures:
        print(f"check-docs accepts docs_good and names all {len(EXPECTED_BAD)} mistakes of docs_bad")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
