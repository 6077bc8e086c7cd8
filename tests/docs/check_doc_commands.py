#!/usr/bin/env python3
"""Every command the README and docs/ show, exercised, so the documentation cannot rot.

Reads README.md and docs/*.md, takes each line of a ```sh block (a trailing backslash
joins the next line; comments and blank lines skipped), each document's lines in order
in a scratch folder that shows the repository's files, and:
  - a line with `frameplan`: parses it with the real executable (FRAMEPLAN_PARSE_ONLY=1:
    the subcommand, its flags, their choices and the files that must exist are checked,
    nothing runs; pipes, globs and redirects through bash); then runs it for real when it
    is quick and writes nothing (QUICK below, no output flag, nothing an earlier command
    of the page wrote), expecting exit status 0. A file an earlier command writes (its
    --out, --db, a redirect) stands as an empty file for the later ones' parse;
  - a script of the repository (`scripts/x.sh`, `bash scripts/x.sh`, `./scripts/...`):
    the file must exist and be executable or run through bash;
  - anything else (cmake, ctest, git, cd, apt): left alone.
Usage: check_doc_commands.py FRAMEPLAN REPO
"""
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

QUICK = {"predict", "plan", "select", "scene", "fuzzy"}
WRITES = ("--out", "--png", "--trace", "--db", "--report", "--residuals", "--csv")


def commands(path):
    out, block, pending, start = [], False, "", 0
    for n, line in enumerate(open(path, encoding="utf-8").read().splitlines(), start=1):
        stripped = line.strip()
        if stripped.startswith("```"):
            block = stripped in ("```sh", "```bash", "```shell") if not block else False
            pending = ""
            continue
        if not block:
            continue
        if not pending:
            start = n
            if not stripped or stripped.startswith("#"):
                continue
        text = pending + stripped
        if text.endswith("\\"):
            pending = text[:-1] + " "
            continue
        pending = ""
        text = re.sub(r"^\$\s+", "", text)
        text = re.split(r"\s+#\s", text, maxsplit=1)[0]  # a trailing comment
        out.append((start, text))
    return out


SAFE = {"frameplan", "printf", "echo", "cat", "head", "tail", "grep", "sort", "wc", "python3", "jq"}


def heads_of(text):
    """The parts of a command line (split at &&, ||, ; and |) and each one's command word."""
    parts = [p for p in re.split(r"\s*(?:&&|\|\||;|\|)\s*", text) if p.strip()]
    out = []
    for part in parts:
        try:
            words = shlex.split(part)
        except ValueError:
            words = part.split()
        while words and re.match(r"^[A-Z_][A-Z0-9_]*=", words[0]):
            words = words[1:]  # VAR=value before the command
        if words and words[0] == "bash" and len(words) > 1:
            words = words[1:]
        out.append((part, words))
    return out


def written_by(words, part):
    """Paths a frameplan command writes: its output flags' values, `db import`'s database,
    and a redirect's target."""
    out = set()
    for i, w in enumerate(words[:-1]):
        if w in WRITES:
            out.add(words[i + 1])
    if words[1:3] == ["db", "import"]:
        out.update(w for w in words[3:] if w.endswith(".sqlite"))
    m = re.search(r">\s*(\S+)", part)
    if m:
        out.add(m.group(1))
    return out


def main():
    frameplan, repo = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    docs = [os.path.join(repo, "README.md")]
    docs += sorted(os.path.join(repo, "docs", f) for f in os.listdir(os.path.join(repo, "docs")) if f.endswith(".md"))
    failures, parsed, ran, scripts = [], 0, 0, 0
    bin_dir = tempfile.mkdtemp(prefix="frameplan_doc_bin_")
    os.symlink(frameplan, os.path.join(bin_dir, "frameplan"))
    env = dict(os.environ, PATH=bin_dir + os.pathsep + os.environ.get("PATH", ""))
    for doc in docs:
        rel = os.path.relpath(doc, repo)
        # Each document's commands run in order in a scratch folder that shows the
        # repository's files (so what they write stays out of the tree); a file an earlier
        # command writes is stood in for by an empty one when a later one reads it.
        scratch = tempfile.mkdtemp(prefix="frameplan_doc_")
        for entry in os.listdir(repo):
            if entry not in (".git", "build"):
                os.symlink(os.path.join(repo, entry), os.path.join(scratch, entry))
        written = set()
        for line, text in commands(doc):
            parts = heads_of(text)
            if not any(w and w[0] == "frameplan" for _, w in parts):
                for _, words in parts:
                    if words and re.match(r"^(\./)?scripts/", words[0]):
                        scripts += 1
                        if not os.path.isfile(os.path.join(repo, words[0])):
                            failures.append(f"{rel}:{line}: {words[0]} is no file of the repository")
                continue
            reads_written = any(w in written for _, words in parts for w in words[1:])
            for path in written:
                target = os.path.join(scratch, path)
                if path.endswith("/"):
                    os.makedirs(target, exist_ok=True)
                elif not os.path.exists(target):
                    os.makedirs(os.path.dirname(target) or scratch, exist_ok=True)
                    open(target, "w").close()
            safe = all(w and w[0] in SAFE for _, w in parts)
            if safe:
                r = subprocess.run(["bash", "-c", text], cwd=scratch, capture_output=True, text=True,
                                   env=dict(env, FRAMEPLAN_PARSE_ONLY="1"), timeout=120)
                checks = [(text, r)]
            else:
                checks = []
                for part, words in parts:
                    if words and words[0] == "frameplan":
                        r = subprocess.run(["bash", "-c", part], cwd=scratch, capture_output=True, text=True,
                                           env=dict(env, FRAMEPLAN_PARSE_ONLY="1"), timeout=60)
                        checks.append((part, r))
            for what, r in checks:
                parsed += 1
                if r.returncode != 0:
                    failures.append(f"{rel}:{line}: `{what}` does not parse (exit {r.returncode}): "
                                    f"{(r.stderr or r.stdout).strip()[:300]}")
            subcommands = [w[1] for _, w in parts if w and w[0] == "frameplan" and len(w) > 1]
            quick = (safe and subcommands and all(c in QUICK for c in subcommands) and not reads_written
                     and not any(a in WRITES or a == "--help" for _, w in parts for a in w))
            if quick and all(r.returncode == 0 for _, r in checks):
                r = subprocess.run(["bash", "-c", text], cwd=scratch, capture_output=True, text=True, env=env,
                                   timeout=300)
                ran += 1
                if r.returncode != 0:
                    failures.append(f"{rel}:{line}: `{text}` exits {r.returncode}: {r.stderr.strip()[:300]}")
            for part, words in parts:
                if words and words[0] == "frameplan":
                    written |= written_by(words, part)
        shutil.rmtree(scratch, ignore_errors=True)
    shutil.rmtree(bin_dir, ignore_errors=True)
    for f in failures:
        print(f, file=sys.stderr)
    print(f"check_doc_commands: {parsed} frameplan command lines parsed, {ran} run, {scripts} scripts found, "
          f"{len(failures)} failure(s) in {len(docs)} documents")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
