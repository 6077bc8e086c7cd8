#!/usr/bin/env python3
"""The module graph, checked: every source file's includes against docs/design.md.

docs/design.md holds two tables this script reads (and so cannot drift from):
  "## Rooms": room | target | files | may use
      files: comma-separated globs (`**` any depth); a file belongs to the first row
      that matches it, so more specific rows come first.
      may use: comma-separated rooms and libraries a room's files may include; a room
      written "ROOM (src)" may be used through its private headers (its src/) too.
  "## Libraries": library | headers
      headers: comma-separated globs of the <...> include names that are that library.
Checked, each a line on stderr and exit status 1 when it fails:
  - every tracked C++/GLSL source outside tests/ and data/ belongs to a room;
  - every include of a room's file resolves to a file of its own room or of a room it
    may use, or is a header of a library it may use (system headers are free);
  - a header under some room's src/ (private to it) is included by that room alone, or by
    a room that names it "ROOM (src)";
  - every room's globs match a file, and its targets are CMake targets.
Usage: scripts/check_layout.py [REPO]   (default: the repository holding this script)
"""
import fnmatch
import os
import re
import subprocess
import sys

SOURCE_EXT = (".cpp", ".h", ".hpp", ".inc", ".comp", ".glsl", ".vert", ".frag")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def glob_match(path, pattern):
    # fnmatch's * crosses '/', so "**" and "*" both match any depth; a pattern without a
    # wildcard names one file or, ending in '/', a folder.
    if pattern.endswith("/"):
        return path.startswith(pattern)
    return fnmatch.fnmatchcase(path, pattern.replace("**", "*"))


def table(text, heading, columns, source):
    """Rows of the first Markdown table after `heading`, as lists of `columns` cells."""
    at = text.find("\n" + heading + "\n")
    if at < 0:
        sys.exit(f"{source}: no section '{heading}'")
    rows, started = [], False
    for n, line in enumerate(text[at:].splitlines()[1:], start=text[:at].count("\n") + 3):
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if not started:
                started = True  # the header row
                continue
            if set("".join(cells)) <= set("-: "):
                continue
            if len(cells) != columns:
                sys.exit(f"{source}:{n}: expected {columns} cells, found {len(cells)}")
            rows.append(([c.replace("`", "") for c in cells], n))
        elif started:
            break
    if not rows:
        sys.exit(f"{source}: the table under '{heading}' is empty")
    return rows


def split_list(cell):
    return [x.strip() for x in cell.split(",") if x.strip() and x.strip() != "-"]


def main():
    repo = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    design_path = os.path.join(repo, "docs", "design.md")
    design = "docs/design.md"
    try:
        text = open(design_path, encoding="utf-8").read()
    except OSError as e:
        sys.exit(f"{design}: cannot read: {e}")
    rooms = []
    for (room, targets, files, may_use), line in table(text, "## Rooms", 4, design):
        uses = split_list(may_use)
        private = {u[: -len("(src)")].strip() for u in uses if u.endswith("(src)")}
        rooms.append({"room": room, "targets": split_list(targets), "files": split_list(files),
                      "may_use": {u[: -len("(src)")].strip() if u.endswith("(src)") else u for u in uses},
                      "private": private, "line": line})
    libraries = {}
    for (name, headers), _ in table(text, "## Libraries", 2, design):
        libraries[name] = split_list(headers)
    names = {r["room"] for r in rooms}
    errors = []
    for r in rooms:
        for u in r["may_use"]:
            if u not in names and u not in libraries:
                errors.append(f"{design}:{r['line']}: room {r['room']} may use '{u}': neither a room nor a library")

    # The files git tracks and those it would (untracked, not ignored), as they are now.
    listed = subprocess.run(["git", "-C", repo, "ls-files", "--cached", "--others", "--exclude-standard"],
                            capture_output=True, text=True, check=True).stdout.split()
    tracked = sorted({f for f in listed if os.path.isfile(os.path.join(repo, f))})
    sources = [f for f in tracked if f.endswith(SOURCE_EXT) and not f.startswith(("tests/", "data/"))]
    tracked_set = set(tracked)

    def room_of(path):
        for r in rooms:
            if any(glob_match(path, g) for g in r["files"]):
                return r
        return None

    # Where a quoted or <frameplan/...> include is looked for: the including file's folder,
    # then every include/ folder and every src/ folder of the tree (private ones included, so
    # that reaching into another room's src/ is found and reported rather than missed).
    include_dirs = sorted({p.split("/include/")[0] + "/include" for p in tracked if "/include/frameplan/" in p})
    include_dirs += sorted({d for d in (os.path.dirname(p) for p in sources) if d.endswith("/src") or d == "cli"})

    def resolve(including, name, quoted):
        candidates = [os.path.normpath(os.path.join(os.path.dirname(including), name))] if quoted else []
        candidates += [os.path.normpath(os.path.join(d, name)) for d in include_dirs]
        for c in candidates:
            if c in tracked_set:
                return c
        if quoted:  # a folder a target adds to its include path (sim/peer): the one such file
            found = [p for p in tracked if p.endswith("/" + name)]
            if len(found) == 1:
                return found[0]
        return None

    cmake_text = ""
    for p in tracked:
        if p.endswith(("CMakeLists.txt", ".cmake")):
            cmake_text += open(os.path.join(repo, p), encoding="utf-8", errors="replace").read()
    used = {r["room"]: 0 for r in rooms}
    for f in sources:
        mine = room_of(f)
        if mine is None:
            errors.append(f"{f}: in no room of {design} (add it to a row's files)")
            continue
        used[mine["room"]] += 1
        try:
            lines = open(os.path.join(repo, f), encoding="utf-8", errors="replace").read().splitlines()
        except OSError as e:
            errors.append(f"{f}: cannot read: {e}")
            continue
        for n, line in enumerate(lines, start=1):
            m = INCLUDE.match(line)
            if not m:
                continue
            quoted, name = m.group(1) == '"', m.group(2)
            target = resolve(f, name, quoted) if (quoted or name.startswith("frameplan/")) else None
            if target is None:
                lib = next((l for l, globs in libraries.items() if any(glob_match(name, g) for g in globs)), None)
                if lib is not None:
                    if lib not in mine["may_use"]:
                        errors.append(f"{f}:{n}: includes <{name}> ({lib}); room {mine['room']} may not use {lib}")
                elif quoted or name.startswith("frameplan/"):
                    # A header the build generates is named in a CMake file.
                    if os.path.basename(name) not in cmake_text:
                        errors.append(f"{f}:{n}: #include \"{name}\" is no file of the repository")
                continue
            owner = room_of(target)
            if owner is None:
                errors.append(f"{f}:{n}: includes {target}, which is in no room")
                continue
            if owner is mine:
                continue
            if owner["room"] not in mine["may_use"]:
                errors.append(f"{f}:{n}: includes {target} (room {owner['room']}); room {mine['room']} may not use it")
            elif "/src/" in target and owner["room"] not in mine["private"]:
                errors.append(f"{f}:{n}: includes {target}, private to room {owner['room']} (its src/)")
    for r in rooms:
        if used[r["room"]] == 0:
            errors.append(f"{design}:{r['line']}: room {r['room']}'s files match no source file")
    for r in rooms:
        for t in r["targets"]:
            if not re.search(r"add_(library|executable)\(\s*" + re.escape(t) + r"\b", cmake_text):
                errors.append(f"{design}:{r['line']}: target {t} of room {r['room']} is no CMake target")
    for e in errors:
        print(e, file=sys.stderr)
    if errors:
        print(f"check_layout: {len(errors)} problem(s) against {design}", file=sys.stderr)
        return 1
    print(f"check_layout: {len(sources)} files in {len(rooms)} rooms, every include allowed by {design}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
