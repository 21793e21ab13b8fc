#!/usr/bin/env python3
"""scripts/sizes.py [ROOT]: the largest source files and functions under ROOT/src (lines), for
the closing notes of refactoring work. A function runs from its `fn` line to the closing brace
at its own indentation; test modules count too, marked."""
import glob
import re
import sys

root = sys.argv[1] if len(sys.argv) > 1 else "."
files, funcs = [], []
for f in sorted(glob.glob(f"{root}/src/**/*.rs", recursive=True)):
    lines = open(f).read().split("\n")
    name = f[len(root) + 1:]
    files.append((len(lines), name))
    in_tests = False
    for i, line in enumerate(lines):
        if re.match(r"^\s*mod tests", line):
            in_tests = True
        m = re.match(r"^(\s*)(pub(\([^)]*\))?\s+)?(const\s+)?fn\s+(\w+)", line)
        if not m or line.rstrip().endswith(";"):
            continue
        indent = len(m.group(1))
        end = i + 1
        while end < len(lines) and not (
            lines[end].startswith(" " * indent + "}")
            and len(lines[end]) - len(lines[end].lstrip()) == indent
        ):
            end += 1
        funcs.append((end - i + 1, f"{name}::{m.group(5)}" + (" (test)" if in_tests else "")))
print("largest files:", ", ".join(f"{n} {f}" for n, f in sorted(files, reverse=True)[:8]))
print("largest functions:", ", ".join(f"{n} {f}" for n, f in sorted(funcs, reverse=True)[:8]))
print("functions over 80 lines:", sum(1 for n, f in funcs if n > 80 and "(test)" not in f))
