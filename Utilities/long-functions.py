#!/usr/bin/env python3
"""Lists the functions of C++ sources longer than a number of lines, longest first.

    python3 Utilities/long-functions.py [--list 80] [--limit 150] [--allowed FILE] [paths...]

A function's length counts the lines from its name to its closing brace. Lambdas and local classes count with the
function that holds them. Prints every function longer than --list lines; exits 1 when one is longer than --limit
(0: no limit), so a CTest can hold the line while the list shows what is left to split. The --allowed file names
functions still over the limit ("path function lines" per line, # comments): each may not grow past its lines. The parser reads text,
not C++: comments, string literals and preprocessor lines are blanked first, then braces are matched and the text
before each opening brace tells a namespace, a class, a data initialiser and a function apart.
"""
import argparse
import os
import re
import sys

SOURCE_SUFFIXES = (".h", ".hxx", ".cxx", ".cpp", ".cc", ".hpp")


def blank_non_code(text):
    """Replaces comments, string and character literals and preprocessor lines by spaces, keeping line breaks."""
    out = []
    i, n = 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c == "#":
            # A preprocessor line, with its continuations.
            j = i
            while j < n and (text[j] != "\n" or text[j - 1] == "\\"):
                j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        if c == "/" and text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
            continue
        if c == "/" and text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        if c == "R" and text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if m:
                end = text.find(")" + m.group(1) + '"', i)
                end = n if end < 0 else end + len(m.group(1)) + 2
                out.append(re.sub(r"[^\n]", " ", text[i:end]))
                i = end
                continue
        if c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():
                out.append(c)  # a digit separator (1'000)
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (min(j, n) - i - 1) + (c if j < n else ""))
            i = j + 1
            continue
        out.append(c)
        line_start = c == "\n" or (line_start and c in " \t")
        i += 1
    return "".join(out)


def classify(header):
    """What an opening brace opens, from the text before it: namespace, class, function (with its name) or other."""
    h = " ".join(header.split())
    if not h:
        return "other", None
    if re.search(r"\bnamespace\b", h) or re.match(r"extern\s*\"", h):
        return "namespace", None
    if re.search(r"\b(class|struct|union|enum)\b", h) and "(" not in h.split(":")[0]:
        return "class", None
    # A function: a parameter list closes the header (after qualifiers, a trailing return type or initialisers).
    depth = 0
    first_open = -1
    for k, ch in enumerate(h):
        if ch == "(":
            if depth == 0 and first_open < 0:
                first_open = k
            depth += 1
        elif ch == ")":
            depth -= 1
    if first_open < 0:
        return "other", None
    if re.search(r"\)\s*:(?!:)", h) and re.search(r"[\w>]$", h):
        return "init", None  # a member's braced initialiser in a constructor's list: "m_W{ v }"
    before = h[:first_open].rstrip()
    if re.search(r"(^|[^=!<>])=($|[^=])", before) and not re.search(r"\boperator\b", before):
        return "other", None  # a variable's initialiser: "x = f(" or "table = {"
    if before.endswith("]") or re.search(r"\b(if|for|while|switch|catch|return)$", before):
        return "other", None
    m = re.search(r"((?:[A-Za-z_]\w*(?:<[^()]*>)?::)*~?(?:operator\s*[^\s(]+|[A-Za-z_]\w*))$", before)
    if not m:
        return "other", None
    return "function", m.group(1)


def functions(path):
    """(name, first line, last line) of every function defined in a file."""
    with open(path, encoding="utf-8", errors="replace") as f:
        text = blank_non_code(f.read())
    found = []
    stack = []  # (kind, name, first line)
    header_start = 0
    line = 1
    line_of = []
    for ch in text:
        line_of.append(line)
        if ch == "\n":
            line += 1
    for i, ch in enumerate(text):
        if ch == "{":
            if any(kind == "function" for kind, _, _ in stack) or (stack and stack[-1][0] == "other"):
                stack.append(("block", None, 0))
            else:
                kind, name = classify(text[header_start:i])
                first = line_of[i]
                if kind == "function":
                    start = text.rfind(name, header_start, i)
                    first = line_of[start] if start >= 0 else line_of[i]
                stack.append((kind, name, first))
            if stack[-1][0] != "init":
                header_start = i + 1
        elif ch == "}":
            kind = None
            if stack:
                kind, name, first = stack.pop()
                if kind == "function":
                    found.append((name, first, line_of[i]))
            if kind != "init":
                header_start = i + 1
        elif ch == ";" and not any(kind in ("function", "block", "other") for kind, _, _ in stack):
            header_start = i + 1
        elif ch == ";" and stack and stack[-1][0] == "class":
            header_start = i + 1
        elif ch == ":" and stack and stack[-1][0] == "class" and re.search(
            r"\b(public|private|protected)\s*$", text[header_start:i]
        ):
            header_start = i + 1
    return found


def sources(paths):
    for path in paths:
        if os.path.isfile(path):
            yield path
            continue
        for root, dirs, files in os.walk(path):
            dirs.sort()
            for name in sorted(files):
                if name.endswith(SOURCE_SUFFIXES):
                    yield os.path.join(root, name)


def production_paths(root):
    """Modules/*/include and Modules/*/src below a repository."""
    modules = os.path.join(root, "Modules")
    return [
        os.path.join(modules, part, sub)
        for part in sorted(os.listdir(modules))
        for sub in ("include", "src")
        if os.path.isdir(os.path.join(modules, part, sub))
    ]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs="*", help="files or folders (default: Modules/*/include and src)")
    parser.add_argument("--list", type=int, default=80, help="list functions longer than this (lines)")
    parser.add_argument("--limit", type=int, default=0, help="fail for a function longer than this (0: never)")
    parser.add_argument("--allowed", help="functions over the limit that may stay, each at most its lines")
    args = parser.parse_args()
    allowed = {}
    if args.allowed:
        with open(args.allowed, encoding="utf-8") as f:
            for line in f:
                words = line.split("#")[0].split()
                if words:
                    allowed[(words[0], " ".join(words[1:-1]))] = int(words[-1])
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    paths = args.paths or production_paths(root)
    rows = []
    for path in sources(paths):
        for name, first, last in functions(path):
            rows.append((last - first + 1, os.path.relpath(path, root), first, name))
    rows.sort(key=lambda row: (-row[0], row[1], row[2]))
    listed = [row for row in rows if row[0] > args.list]
    for length, path, first, name in listed:
        print(f"{length:5d}  {path}:{first}  {name}")
    print(f"{len(listed)} functions over {args.list} lines")
    over = []
    for length, path, first, name in rows:
        cap = allowed.get((path, name), args.limit)
        if args.limit and length > max(cap, args.limit):
            over.append(f"{path}:{first} {name}: {length} lines (at most {max(cap, args.limit)})")
    for row in over:
        print("error: " + row)
    if over:
        print(f"error: {len(over)} functions over their limit; split them into named steps")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
