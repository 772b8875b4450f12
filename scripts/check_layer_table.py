#!/usr/bin/env python3
"""Checks README.md's "Layout" table against the layer table the build uses (<build>/layers.txt, written by
cmake/GrconvLayers.cmake from cmake/LayerTable.cmake): the same rows in the same order, each with the same folder,
libraries and allowed rows. Usage: check_layer_table.py README.md BUILD/layers.txt"""
import re
import sys


def readme_rows(path):
    text = open(path, encoding="utf-8").read()
    section = text.split("## Layout", 1)[1].split("\n## ", 1)[0]
    rows = []
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 4 or not re.search(r"`grconv(::|_)", cells[1]):
            continue  # the header, the separator, and rows that are no layer (programs' folders, tests, data)
        folder = cells[0].strip("`")
        targets = set(re.findall(r"`(grconv(?:::|_)\w+)`", cells[1]))
        may_link = set(re.findall(r"`([\w/]+/)`", cells[2]))
        rows.append((folder, targets, may_link))
    return rows


def build_rows(path):
    rows = []
    folders = {}
    for line in open(path, encoding="utf-8"):
        name, folder, targets, may_link = line.rstrip("\n").split("|")
        folders[name] = folder
        rows.append((folder, set(targets.split()), [n for n in may_link.split()]))
    return [(f, t, {folders[n] for n in m}) for f, t, m in rows]


def main():
    readme, build = readme_rows(sys.argv[1]), build_rows(sys.argv[2])
    problems = []
    if [r[0] for r in readme] != [r[0] for r in build]:
        problems.append(f"rows differ: README {[r[0] for r in readme]}\n  cmake/LayerTable.cmake {[r[0] for r in build]}")
    for (folder, targets, may_link), (_, b_targets, b_may_link) in zip(readme, build):
        if targets != b_targets:
            problems.append(f"{folder}: README names {sorted(targets)}, the table {sorted(b_targets)}")
        if may_link != b_may_link:
            problems.append(f"{folder}: README may link {sorted(may_link)}, the table {sorted(b_may_link)}")
    for p in problems:
        print("layer table:", p, file=sys.stderr)
    if not problems:
        print(f"layer table: README.md matches cmake/LayerTable.cmake ({len(build)} rows)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
