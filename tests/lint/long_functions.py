#!/usr/bin/env python3
"""Function length lint: no function body in src/ or apps/ runs over MAX_LINES lines unless a
comment starting with "Long:" in the three lines above its first line says why.

A function here is a brace block opened at namespace or class scope (not inside another
function), found by counting braces outside strings, characters and comments. Sources are
clang-formatted, so this is reliable enough to fail on a real long function; it prints
file:line and the length of each one it refuses.

    tests/lint/long_functions.py [REPO_ROOT]
"""
import os
import re
import sys

MAX_LINES = 150
ROOTS = ("src", "apps")


def code_of(line):
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])*'", "''", line)
    return line.split("//")[0]


def long_functions(path):
    lines = open(path, encoding="utf-8", errors="replace").read().split("\n")
    scopes = []  # 'n' namespace, 't' type, 'f' function or anything inside one
    start = None  # (first line index, scope depth) of the function being read
    in_block_comment = False
    for i, raw in enumerate(lines):
        if raw.lstrip().startswith("#"):
            continue
        code = code_of(raw)
        if in_block_comment:
            if "*/" not in code:
                continue
            code = code.split("*/", 1)[1]
            in_block_comment = False
        code = re.sub(r"/\*.*?\*/", "", code)
        if "/*" in code:
            code, in_block_comment = code.split("/*", 1)[0], True
        for ch in code:
            if ch == "{":
                if "f" in scopes:
                    scopes.append("f")
                elif re.match(r"^\s*(namespace\b|extern \"C\")", code):
                    scopes.append("n")
                elif re.match(r"^\s*((template\s*<.*>\s*)?(struct|class|union|enum)\b)", code):
                    scopes.append("t")
                else:
                    scopes.append("f")
                    start = (i, len(scopes))
            elif ch == "}" and scopes:
                if start and len(scopes) == start[1]:
                    first = start[0]
                    # The signature may span lines: look above its first line for the reason.
                    sig = first
                    while sig > 0 and lines[sig - 1].strip() and not lines[sig - 1].strip().endswith(
                            (";", "}", "{")) and not lines[sig - 1].lstrip().startswith("//"):
                        sig -= 1
                    length = i - first + 1
                    above = " ".join(lines[max(0, sig - 3):sig])
                    if length > MAX_LINES and "// Long:" not in above:
                        yield first + 1, length
                    start = None
                scopes.pop()


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    bad = []
    for top in ROOTS:
        for folder, _, files in os.walk(os.path.join(root, top)):
            for name in sorted(files):
                if name.endswith((".cpp", ".h")):
                    path = os.path.join(folder, name)
                    for line, length in long_functions(path):
                        bad.append(f"{os.path.relpath(path, root)}:{line}: function of {length} lines "
                                   f"(over {MAX_LINES}): split it, or say why in a '// Long:' "
                                   "comment above it")
    for b in bad:
        print(b)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
