#!/usr/bin/env python3
"""Keeps README.md and docs/ true to the repository and to the binary (run by `make test`).

Checks, in README.md and docs/**/*.md under --root:
  links     every relative link and image resolves to a file or folder, and a #anchor to a
            heading of the target page (GitHub's heading ids);
  paths     a path in code (`tools/x.sh`, `control/distance.h`) whose first folder is one of the
            repository's top-level folders exists (or, for a header, under <folder>/include/pointguard/);
  commands  every `pointguard ...` quoted in code names subcommands that `pointguard --help`
            lists, and every --option it quotes appears in that subcommand's --help; in a table
            whose header starts with "command" and has an "option" column, each row's first
            code span is a command and its option cell's --options belong to it.
Everything is derived from the docs and the binary: there is no list of commands here.
Exit 0 when all hold, 1 with one line per problem (file:line: what) otherwise.
"""
import argparse
import concurrent.futures
import glob
import os
import re
import shlex
import subprocess
import sys

CODE_FENCE = re.compile(r"^\s*(```+|~~~+)\s*([\w+-]*)")
# Code in these languages uses `pointguard` as a namespace or a path, never as a command.
NON_SHELL_LANGUAGES = {"cpp", "c++", "c", "h", "hpp", "yaml", "yml", "json", "xml", "cmake", "idl", "python", "py"}
LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*(<[^>]*>|[^)\s]+)(?:\s+\"[^\"]*\")?\s*\)")
REFERENCE_DEFINITION = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*(\S+)")
HTML_LINK = re.compile(r"\b(?:src|href)=\"([^\"]+)\"")
HTML_ANCHOR = re.compile(r"<a\s+(?:id|name)=\"([^\"]+)\"")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
INLINE_CODE = re.compile(r"(`+)(.+?)\1", re.S)
OPTION = re.compile(r"--[A-Za-z0-9][A-Za-z0-9_-]*")
PLACEHOLDER = re.compile(r"^(<.*>|[A-Z][A-Z0-9_]*(\.\.\.)?)$")
SHELL_PUNCTUATION = set("();<>|&")


class Problems:
    def __init__(self):
        self.lines = []
        self.checked = {"links": 0, "paths": 0, "commands": 0}

    def add(self, path, line, message):
        self.lines.append(f"{path}:{line}: {message}")


class Page:
    """One markdown file split into prose (with line numbers) and code (with its language)."""

    def __init__(self, root, path):
        self.path = path
        self.rel = os.path.relpath(path, root)
        with open(path, encoding="utf-8") as f:
            self.lines = f.read().split("\n")
        self.prose = []  # (line number, text) outside code blocks
        self.blocks = []  # (first line number, language, [lines]) of fenced and indented code
        fence, language, block, start = None, "", [], 0
        indented = False  # inside an indented code block
        previous_blank, in_list = True, False
        for number, text in enumerate(self.lines, 1):
            if fence:
                if re.match(r"^\s*" + re.escape(fence[0]) + "{" + str(len(fence)) + r",}\s*$", text):
                    self.blocks.append((start, language, block))
                    fence, block = None, []
                else:
                    block.append(text)
                continue
            is_indented = text.startswith("    ") or text.startswith("\t")
            if indented:
                if is_indented or not text.strip():
                    block.append(text)
                    continue
                self.blocks.append((start, "indented", block))
                indented, block, previous_blank = False, [], True
            opening = CODE_FENCE.match(text)
            if opening:
                fence, language, block, start = opening.group(1), opening.group(2).lower(), [], number + 1
                continue
            if is_indented and previous_blank and not in_list:
                indented, block, start = True, [text], number
                continue
            self.prose.append((number, text))
            if text.strip():
                # An indented line after a list item continues the item, it is not code.
                in_list = bool(re.match(r"^\s*([-*+]|\d+[.)])\s", text)) or (in_list and text.startswith(" "))
            previous_blank = not text.strip()
        if block:
            self.blocks.append((start, language if fence else "indented", block))

    def prose_text(self):
        """Prose joined back, with each line's number, for spans that cross a line break."""
        return "\n".join(text for _, text in self.prose), [n for n, _ in self.prose]

    def anchors(self):
        ids, seen = set(), {}
        for _, text in self.prose:
            for anchor in HTML_ANCHOR.findall(text):
                ids.add(anchor)
            heading = HEADING.match(text)
            if not heading:
                continue
            slug = Slug(heading.group(2))
            count = seen.get(slug, 0)
            seen[slug] = count + 1
            ids.add(slug if count == 0 else f"{slug}-{count}")
        return ids

    def inline_code(self):
        """(line number, code) for every inline code span in the prose."""
        text, numbers = self.prose_text()
        starts = [0]
        for line in text.split("\n")[:-1]:
            starts.append(starts[-1] + len(line) + 1)
        for match in INLINE_CODE.finditer(text):
            if "\n\n" in match.group(2):
                continue
            index = _LineIndex(starts, match.start())
            yield numbers[index], match.group(2).replace("\n", " ").strip()


def _LineIndex(starts, offset):
    low, high = 0, len(starts) - 1
    while low < high:
        middle = (low + high + 1) // 2
        if starts[middle] <= offset:
            low = middle
        else:
            high = middle - 1
    return low


def Slug(heading):
    """GitHub's id for a heading: rendered text, lower case, punctuation dropped, spaces to '-'."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # links keep their text
    text = re.sub(r"<[^>]+>", "", text)  # inline HTML
    text = text.replace("`", "").replace("*", "")
    text = re.sub(r"(?<!\w)_+|_+(?!\w)", "", text)  # _emphasis_, not snake_case
    text = text.strip().lower()
    text = "".join(c for c in text if c.isalnum() or c in " _-")
    return text.replace(" ", "-")


def StripTableEscapes(text):
    return text.replace("\\|", "|")


def SplitTableRow(text):
    cells = re.split(r"(?<!\\)\|", text.strip())
    if cells and cells[0] == "":
        cells = cells[1:]
    if cells and cells[-1] == "":
        cells = cells[:-1]
    return [c.strip() for c in cells]


# ---- links -------------------------------------------------------------------------------------

def CheckLinks(pages, root, problems):
    by_path = {os.path.realpath(p.path): p for p in pages}
    anchor_cache = {}

    def anchors_of(path):
        real = os.path.realpath(path)
        if real not in anchor_cache:
            page = by_path.get(real) or Page(root, path)
            anchor_cache[real] = page.anchors()
        return anchor_cache[real]

    for page in pages:
        text, numbers = page.prose_text()
        # Inline code is not a link: blank it out, keeping offsets.
        text = INLINE_CODE.sub(lambda m: " " * len(m.group(0)) if "\n\n" not in m.group(2) else m.group(0), text)
        starts = [0]
        for line in text.split("\n")[:-1]:
            starts.append(starts[-1] + len(line) + 1)
        targets = [(m.start(), m.group(1)) for m in LINK.finditer(text)]
        targets += [(m.start(), m.group(1)) for m in HTML_LINK.finditer(text)]
        for index, (_, line_text) in enumerate(page.prose):
            definition = REFERENCE_DEFINITION.match(line_text)
            if definition:
                targets.append((starts[index], definition.group(1)))
        for offset, target in targets:
            line = numbers[_LineIndex(starts, offset)]
            problems.checked["links"] += 1
            target = target.strip("<>")
            if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", target):  # http:, mailto:, file: ...
                continue
            path_part, _, anchor = target.partition("#")
            if path_part:
                resolved = os.path.normpath(os.path.join(os.path.dirname(page.path), path_part))
                if not os.path.exists(resolved):
                    problems.add(page.rel, line, f"broken link '{target}': {os.path.relpath(resolved, root)} does not exist")
                    continue
            else:
                resolved = page.path
            if anchor and resolved.endswith(".md") and os.path.isfile(resolved):
                if anchor not in anchors_of(resolved):
                    problems.add(page.rel, line, f"broken link '{target}': no heading with id '{anchor}' in "
                                 f"{os.path.relpath(resolved, root)}")


# ---- paths in code -----------------------------------------------------------------------------

def TopLevelFolders(root, excluded):
    folders = set()
    for name in os.listdir(root):
        full = os.path.join(root, name)
        if not os.path.isdir(full) or name.startswith(".") or name == "out" or name.startswith("build"):
            continue
        if any(os.path.realpath(full) == os.path.realpath(e) for e in excluded):
            continue
        folders.add(name)
    return folders


def CodeTokens(code):
    for token in code.split():
        token = token.strip("\"'(),;:[]{}")
        if token:
            yield token


def CheckPaths(pages, root, excluded, problems):
    folders = TopLevelFolders(root, excluded)

    def check(page, line, token):
        first, slash, rest = token.partition("/")
        if not slash or first not in folders or re.search(r"[<>$%{}]|\.\.\.", token):
            return
        problems.checked["paths"] += 1
        candidates = [os.path.join(root, token)]
        if rest:  # a header named as its include path: control/distance.h
            candidates.append(os.path.join(root, first, "include", "pointguard", token))
        for candidate in candidates:
            if glob.has_magic(candidate) and glob.glob(candidate):
                return
            if os.path.exists(candidate.rstrip("/")) or os.path.exists(candidate):
                return
        problems.add(page.rel, line, f"'{token}' is not a file or folder of the repository")

    for page in pages:
        for line, code in page.inline_code():
            for token in CodeTokens(code):
                check(page, line, token)
        for start, language, block in page.blocks:
            if language in ("cpp", "c++", "c"):  # #include paths are relative to include/
                continue
            for offset, text in enumerate(block):
                for token in CodeTokens(text.split("#")[0] if language not in ("yaml", "yml") else text):
                    check(page, start + offset, token)


# ---- commands ----------------------------------------------------------------------------------

class Binary:
    def __init__(self, path, source_root):
        self.path = path
        self.env = dict(os.environ)
        loopback = os.path.join(source_root, "app", "dds", "cyclonedds-loopback.xml")
        if os.path.exists(loopback):
            self.env["CYCLONEDDS_URI"] = "file://" + loopback
        self.cache = {}
        self.reported_failure = False

    def prefetch(self):
        """Every first-level subcommand's --help at once: each exec of the binary waits mostly
        for the loader on a busy machine, so in parallel they take the time of one."""
        ok, _, subcommands, _ = self.help([])
        if ok:
            with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
                list(pool.map(lambda name: self.help([name]), sorted(subcommands)))

    def help(self, words):
        """(ok, text, subcommands, takes_positionals) of `pointguard WORDS --help`."""
        key = tuple(words)
        if key not in self.cache:
            try:
                done = subprocess.run([self.path, *words, "--help"], capture_output=True, text=True,
                                      timeout=60, env=self.env)
                text = done.stdout + done.stderr
                ok = done.returncode == 0
            except (OSError, subprocess.TimeoutExpired) as e:
                text, ok = str(e), False
            self.cache[key] = (ok, text, HelpSubcommands(text), HelpTakesPositionals(text))
        return self.cache[key]


def HelpSections(text):
    """CLI11's help: a section title ("Subcommands:", "POSITIONALS:") alone at the start of a line."""
    sections, current = {}, None
    for line in text.split("\n"):
        title = re.match(r"^([A-Za-z][A-Za-z ]*):\s*$", line)
        if title:
            current = title.group(1).upper()
            sections[current] = []
        elif current:
            sections[current].append(line)
    return sections


def HelpSubcommands(text):
    names = set()
    for line in HelpSections(text).get("SUBCOMMANDS", []):
        word = re.match(r"^\s+([A-Za-z0-9][\w-]*)", line)
        if word:
            names.add(word.group(1))
    return names


def HelpTakesPositionals(text):
    return "POSITIONALS" in HelpSections(text)


def HelpHasOption(text, option):
    return re.search(r"(?<![\w-])" + re.escape(option) + r"(?![\w-])", text) is not None


def Shell(text):
    lexer = shlex.shlex(text, posix=True, punctuation_chars=True)
    lexer.whitespace_split = True
    try:
        return list(lexer)
    except ValueError:  # an unbalanced quote in prose-like code: fall back to words
        return text.split()


def Invocations(code):
    """Each `pointguard ARGS` in a shell text, as its argument list (up to |, ;, && ...)."""
    tokens = Shell(code)
    for i, token in enumerate(tokens):
        # build/bin/pointguard after an option (`--pointguard build/bin/pointguard`) is a value.
        as_path = token.endswith("/pointguard") and not (i > 0 and tokens[i - 1].startswith("-"))
        if token != "pointguard" and not as_path:
            continue
        args = []
        for arg in tokens[i + 1:]:
            if arg and all(c in SHELL_PUNCTUATION for c in arg):
                break
            args.append(arg)
        yield args


def CheckInvocation(binary, args, where, quoted, problems, extra_options=()):
    problems.checked["commands"] += 1
    ok, text, subcommands, positionals = binary.help([])
    if not ok:
        if not binary.reported_failure:
            problems.add(*where, f"`{binary.path} --help` failed: {' '.join(text.split())[:200]}")
            binary.reported_failure = True
        return
    path, helps, rest = [], [text], list(args)
    while rest and not rest[0].startswith("-"):
        word = rest[0]
        if word in subcommands:
            path.append(word)
            rest.pop(0)
            ok, text, subcommands, positionals = binary.help(path)
            if not ok:
                problems.add(*where, f"`pointguard {' '.join(path)} --help` failed: {' '.join(text.split())[:200]}")
                return
            helps.append(text)
            continue
        if PLACEHOLDER.match(word) and not path:
            return  # `pointguard COMMAND --help`: a placeholder, nothing to check
        if subcommands and not positionals:
            shown = f"pointguard {' '.join(path)}".strip()
            problems.add(*where, f"unknown subcommand '{word}' in `{quoted}` (`{shown} --help` lists: "
                         f"{', '.join(sorted(subcommands))})")
            return
        break
    if not path and (extra_options or any(not a.startswith("-") for a in rest)):
        problems.add(*where, f"`{quoted}` names no subcommand")
        return
    options = [m.group(1) for m in (re.match(r"^\[?(--[A-Za-z0-9][\w-]*)", arg) for arg in rest) if m]
    for option in list(dict.fromkeys(options + list(extra_options))):
        if not any(HelpHasOption(h, option) for h in (helps[1:] or helps)):
            problems.add(*where, f"unknown option {option} of `pointguard {' '.join(path)}` in `{quoted}`")


def CheckCommands(pages, binary, problems):
    for page in pages:
        for line, code in page.inline_code():
            code = StripTableEscapes(code)
            for args in Invocations(code):
                CheckInvocation(binary, args, (page.rel, line), code, problems)
        for start, language, block in page.blocks:
            if language in NON_SHELL_LANGUAGES:
                continue
            joined, first = "", None
            for offset, text in enumerate(block + [""]):
                if first is None:
                    first = start + offset
                if text.rstrip().endswith("\\"):
                    joined += text.rstrip()[:-1] + " "
                    continue
                joined += text
                for args in Invocations(joined):
                    CheckInvocation(binary, args, (page.rel, first), " ".join(["pointguard", *args]), problems)
                joined, first = "", None
        CheckCommandTables(page, binary, problems)


def CheckCommandTables(page, binary, problems):
    """A table headed `| command | ... | ...option... |`: each row is a command and its options."""
    header, option_column = None, None
    for number, text in page.prose:
        if not text.lstrip().startswith("|"):
            header = None
            continue
        cells = SplitTableRow(text)
        if header is None:
            header = [c.lower() for c in cells]
            option_column = next((i for i, c in enumerate(header) if "option" in c), None)
            if not header or header[0] != "command" or option_column is None:
                option_column = None
            continue
        if option_column is None or all(re.fullmatch(r":?-+:?", c) for c in cells):
            continue
        spans = [m.group(2) for m in INLINE_CODE.finditer(cells[0])]
        if not spans:
            continue
        command = StripTableEscapes(spans[0])
        options = []
        if option_column < len(cells):
            for span in INLINE_CODE.finditer(cells[option_column]):
                options += OPTION.findall(StripTableEscapes(span.group(2)))
        args = Shell(command)
        args = [a for a in args if not all(c in SHELL_PUNCTUATION for c in a)]
        CheckInvocation(binary, args, (page.rel, number), "pointguard " + command, problems, options)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--root", required=True, help="repository root: README.md and docs/ are read from it")
    parser.add_argument("--pointguard", required=True, help="the built pointguard binary")
    parser.add_argument("--exclude", action="append", default=[], help="a folder that is not the repository's (the build tree)")
    args = parser.parse_args()

    root = os.path.realpath(args.root)
    files = [os.path.join(root, "README.md")] if os.path.exists(os.path.join(root, "README.md")) else []
    files += sorted(glob.glob(os.path.join(root, "docs", "**", "*.md"), recursive=True))
    if not files:
        print(f"check-docs: no README.md or docs/*.md under {root}", file=sys.stderr)
        return 1
    if not os.access(args.pointguard, os.X_OK):
        print(f"check-docs: --pointguard '{args.pointguard}' is not an executable", file=sys.stderr)
        return 1
    pages = [Page(root, f) for f in files]
    problems = Problems()
    CheckLinks(pages, root, problems)
    CheckPaths(pages, root, args.exclude, problems)
    binary = Binary(args.pointguard, root)
    binary.prefetch()
    CheckCommands(pages, binary, problems)
    for line in problems.lines:
        print(line)
    counts = ", ".join(f"{n} {what}" for what, n in problems.checked.items())
    print(f"check-docs: {len(files)} pages ({counts}), {len(problems.lines)} problems", file=sys.stderr)
    return 1 if problems.lines else 0


if __name__ == "__main__":
    sys.exit(main())
