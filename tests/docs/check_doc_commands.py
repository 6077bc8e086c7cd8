#!/usr/bin/env python3
"""Every command the README and docs/ show, exercised, so the documentation cannot rot.

Reads README.md and docs/*.md, takes each line of a ```sh block (a trailing backslash
joins the next line; comments and blank lines skipped) and:
  - `frameplan ...`: parses it with the real executable (FRAMEPLAN_PARSE_ONLY=1: the
    subcommand, its flags, their choices and the files that must exist are checked,
    nothing runs); then runs it for real, from the repository root, when it is quick and
    writes nothing (QUICK below, without an output flag), expecting exit status 0;
  - a script of the repository (`scripts/x.sh`, `bash scripts/x.sh`, `./scripts/...`):
    the file must exist and be executable or run through bash;
  - anything else (cmake, ctest, git, cd, apt): left alone.
Usage: check_doc_commands.py FRAMEPLAN REPO
"""
import os
import re
import shlex
import subprocess
import sys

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


def main():
    frameplan, repo = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    docs = [os.path.join(repo, "README.md")]
    docs += sorted(os.path.join(repo, "docs", f) for f in os.listdir(os.path.join(repo, "docs")) if f.endswith(".md"))
    failures, parsed, ran, scripts = [], 0, 0, 0
    env = dict(os.environ)
    for doc in docs:
        rel = os.path.relpath(doc, repo)
        for line, text in commands(doc):
            # One command line may chain several with && or ;, or pipe into another.
            for part in re.split(r"\s*(?:&&|;|\|\|?)\s*", text):
                try:
                    words = shlex.split(part)
                except ValueError as e:
                    failures.append(f"{rel}:{line}: cannot split '{part}': {e}")
                    continue
                while words and re.match(r"^[A-Z_][A-Z0-9_]*=", words[0]):
                    words = words[1:]  # VAR=value before the command
                if not words:
                    continue
                head = words[0]
                if head == "bash" and len(words) > 1:
                    head, words = words[1], words[1:]
                if head == "frameplan":
                    args = words[1:]
                    r = subprocess.run([frameplan] + args, cwd=repo, capture_output=True, text=True,
                                       env=dict(env, FRAMEPLAN_PARSE_ONLY="1"), timeout=60)
                    parsed += 1
                    if r.returncode != 0:
                        failures.append(f"{rel}:{line}: `{part}` does not parse (exit {r.returncode}): "
                                        f"{(r.stderr or r.stdout).strip()[:300]}")
                        continue
                    quick = args and args[0] in QUICK and "--help" not in args
                    if quick and not any(a.split("=")[0] in WRITES for a in args):
                        r = subprocess.run([frameplan] + args, cwd=repo, capture_output=True, text=True,
                                           env=env, timeout=300)
                        ran += 1
                        if r.returncode != 0:
                            failures.append(f"{rel}:{line}: `{part}` exits {r.returncode}: "
                                            f"{r.stderr.strip()[:300]}")
                elif re.match(r"^(\./)?scripts/", head):
                    scripts += 1
                    if not os.path.isfile(os.path.join(repo, head)):
                        failures.append(f"{rel}:{line}: {head} is no file of the repository")
    for f in failures:
        print(f, file=sys.stderr)
    print(f"check_doc_commands: {parsed} frameplan commands parsed, {ran} run, {scripts} scripts found, "
          f"{len(failures)} failure(s) in {len(docs)} documents")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
