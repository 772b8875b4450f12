#!/usr/bin/env python3
"""Checks a .deb's Depends: against the programs it ships. Every shared library a program in usr/bin needs (its
ELF NEEDED entries, readelf) belongs to a Debian package (this machine's dpkg database: the library packages have
the same names on amd64 and arm64), and Depends: must name exactly those packages: none missing, none extra.
--forbid REGEX (repeatable) fails when a program needs a library whose name matches (e.g. roscpp in an edge
package built without ROS 1). Usage: check_depends.py DEB EXTRACTED_ROOT [--forbid REGEX]..."""
import argparse
import glob
import os
import re
import subprocess
import sys


def needed_libraries(program):
    out = subprocess.run(["readelf", "-d", program], capture_output=True, text=True, check=True).stdout
    return re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", out)


def package_of(soname, cache={}):
    if re.match(r"ld-linux-[\w-]+\.so\.\d+$", soname):
        return {"libc6"}  # the dynamic loader (another architecture's is not installed under /lib here)
    if soname not in cache:
        # The library's path on this machine (any architecture's copy gives the package's name).
        paths = [p for d in ("/lib", "/usr/lib") for p in glob.glob(f"{d}/*/{soname}") + glob.glob(f"{d}/{soname}")]
        owners = set()
        for path in paths:
            res = subprocess.run(["dpkg", "-S", path], capture_output=True, text=True)
            for line in res.stdout.splitlines():
                owners.update(o.strip().split(":")[0] for o in line.split(": ", 1)[0].split(","))
        if not owners:
            # /lib is a link to /usr/lib on Debian 12: dpkg knows the file under the other name.
            for path in paths:
                other = path.replace("/usr/lib/", "/lib/", 1) if path.startswith("/usr/lib/") else "/usr" + path
                res = subprocess.run(["dpkg", "-S", other], capture_output=True, text=True)
                for line in res.stdout.splitlines():
                    owners.update(o.strip().split(":")[0] for o in line.split(": ", 1)[0].split(","))
        cache[soname] = owners
    return cache[soname]


def depends_of(deb):
    field = subprocess.run(["dpkg-deb", "--field", deb, "Depends"], capture_output=True, text=True, check=True).stdout
    names = set()
    for item in field.replace("\n", " ").split(","):
        if item.strip():
            names.add(re.split(r"[\s(|]", item.strip(), 1)[0])
    return names


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("deb")
    parser.add_argument("root")
    parser.add_argument("--forbid", action="append", default=[])
    args = parser.parse_args()
    programs = sorted(glob.glob(os.path.join(args.root, "usr/bin/*")))
    needed = {}  # package -> the libraries that need it
    problems = []
    for program in programs:
        for soname in needed_libraries(program):
            for pattern in args.forbid:
                if re.search(pattern, soname):
                    problems.append(f"{os.path.basename(program)} needs {soname}, which this package must not "
                                    f"(matches {pattern})")
            owners = package_of(soname)
            if not owners:
                problems.append(f"{os.path.basename(program)} needs {soname}, which no package on this machine has")
            for owner in owners:
                needed.setdefault(owner, set()).add(soname)
    depends = depends_of(args.deb)
    name = os.path.basename(args.deb)
    for package in sorted(set(needed) - depends):
        problems.append(f"Depends: lacks {package} ({', '.join(sorted(needed[package]))})")
    for package in sorted(depends - set(needed)):
        problems.append(f"Depends: names {package}, which no shipped program needs")
    for p in problems:
        print(f"check_depends {name}: {p}", file=sys.stderr)
    if not problems:
        print(f"check_depends {name}: Depends: is what its {len(programs)} programs need ({len(depends)} packages)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
