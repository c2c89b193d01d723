#!/usr/bin/env python3
"""clang-tidy over the sources of a compile database, skipping a file that has already
passed on this machine with the same content and the same compile flags.

Used by scripts/run-static-checks.sh. A file's key is a SHA-256 over everything that can
change what clang-tidy reports for it:

  - clang-tidy's version and the .clang-tidy files that apply to it (the check list);
  - its compile command, with the checkout's path replaced by a placeholder (every CI run
    is a fresh clone at a new path, and a path alone changes no finding);
  - the translation unit as clang preprocesses it with those flags, comments kept (-C:
    a NOLINT is a comment) and line markers dropped (-P), the checkout's path again
    replaced: this covers the file, every project header it includes (where clang-tidy's
    header filter reports findings too) and every system header, so an edit anywhere in
    the include tree or an upgraded package changes the key.

Only passes are recorded (an empty file named by the key under the cache directory); a
finding is reported every time. A file whose preprocessing fails has no key and is always
analysed, and an empty cache (a new machine) analyses every file.
"""

import argparse
import concurrent.futures
import hashlib
import json
import os
import re
import shlex
import subprocess
import sys
import time

CACHE_FORMAT = b"gearrattle clang-tidy pass cache, format 1\n"


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", required=True, help="holds compile_commands.json")
    parser.add_argument("--source-root", required=True, help="the checkout (placeholder)")
    parser.add_argument("--clang-tidy", default="clang-tidy-14")
    parser.add_argument("--clang", default="clang++-14", help="preprocesses for the key")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--cache-dir", default=os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"),
        "gearrattle", "clang-tidy"))
    parser.add_argument("--no-cache", action="store_true",
                        help="analyse every file (the passes are still recorded)")
    parser.add_argument("--log", required=True, help="clang-tidy's output of every file")
    parser.add_argument("patterns", nargs="+", help="regular expressions over file paths")
    return parser.parse_args()


def selected_entries(build_dir, patterns):
    with open(os.path.join(build_dir, "compile_commands.json"), encoding="utf-8") as f:
        database = json.load(f)
    regexes = [re.compile(p) for p in patterns]
    entries = {}
    for entry in database:
        path = os.path.normpath(os.path.join(entry["directory"], entry["file"]))
        if any(r.search(path) for r in regexes):
            entries[path] = entry  # one entry per file: the last wins, as in clang-tidy
    return [entries[p] for p in sorted(entries)]


def arguments_of(entry):
    if "arguments" in entry:
        return list(entry["arguments"])
    return shlex.split(entry["command"])


def without_output(args):
    """The compile arguments less the compiler, the output and the dependency file."""
    kept, skip = [], False
    for arg in args[1:]:
        if skip:
            skip = False
            continue
        if arg in ("-o", "-MF", "-MT", "-MQ"):
            skip = True
            continue
        if arg in ("-c", "-MD", "-MMD") or arg.startswith(("-o", "-MF", "-MT", "-MQ")):
            continue
        kept.append(arg)
    return kept


def tidy_configs(path, root):
    """The contents of every .clang-tidy from the root down to the file's folder."""
    configs, folder = [], os.path.dirname(path)
    while True:
        candidate = os.path.join(folder, ".clang-tidy")
        if os.path.isfile(candidate):
            with open(candidate, "rb") as f:
                configs.append(f.read())
        if os.path.samefile(folder, root) or os.path.dirname(folder) == folder:
            break
        folder = os.path.dirname(folder)
    return configs


def key_of(entry, root, tidy_version, clang):
    path = os.path.normpath(os.path.join(entry["directory"], entry["file"]))
    root_bytes = root.encode()
    args = without_output(arguments_of(entry))
    preprocess = [clang, "-E", "-P", "-C", "-Wno-unknown-warning-option", "-w"] + args
    result = subprocess.run(preprocess, cwd=entry["directory"], capture_output=True)
    if result.returncode != 0:
        return path, None
    digest = hashlib.sha256(CACHE_FORMAT)
    digest.update(tidy_version)
    for config in tidy_configs(path, root):
        digest.update(b"\0config\0" + config)
    digest.update(b"\0args\0" + "\0".join(args).encode().replace(root_bytes, b"@ROOT@"))
    digest.update(b"\0file\0" + os.path.relpath(path, root).encode())
    digest.update(b"\0tu\0" + result.stdout.replace(root_bytes, b"@ROOT@"))
    return path, digest.hexdigest()


def run_tidy(path, clang_tidy, build_dir):
    result = subprocess.run([clang_tidy, "-quiet", "-p", build_dir, path],
                            capture_output=True, text=True)
    return path, result.returncode, result.stdout + result.stderr


def main():
    args = parse_args()
    started = time.monotonic()
    root = os.path.realpath(args.source_root)
    build_dir = os.path.realpath(args.build_dir)
    entries = selected_entries(build_dir, args.patterns)
    if not entries:
        print("static checks: no source matches " + " ".join(args.patterns), file=sys.stderr)
        return 2
    tidy_version = subprocess.run([args.clang_tidy, "--version"], capture_output=True,
                                  check=True).stdout
    os.makedirs(args.cache_dir, exist_ok=True)

    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        keys = dict(pool.map(lambda e: key_of(e, root, tidy_version, args.clang), entries))
    passed_before = [p for p, k in keys.items()
                     if k and not args.no_cache
                     and os.path.exists(os.path.join(args.cache_dir, k))]
    to_analyse = [p for p in keys if p not in passed_before]
    keyed = time.monotonic() - started

    failed = []
    with open(args.log, "w", encoding="utf-8") as log, \
            concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        for path, status, output in pool.map(
                lambda p: run_tidy(p, args.clang_tidy, build_dir), to_analyse):
            log.write(f"==== {os.path.relpath(path, root)}: exit {status}\n{output}")
            if status != 0:
                failed.append((path, output))
            elif keys[path]:
                open(os.path.join(args.cache_dir, keys[path]), "wb").close()

    for path, output in failed:
        findings = sorted({line for line in output.splitlines()
                           if re.search(r"(warning|error):", line)})
        print(f"{os.path.relpath(path, root)}:")
        print("\n".join("  " + line for line in findings) or "  " + output.strip()[-2000:])
    summary = (f"{len(entries)} files, {len(to_analyse)} analysed, {len(passed_before)} "
               f"passed before with the same content and flags (keys {keyed:.0f} s, "
               f"in all {time.monotonic() - started:.0f} s)")
    if failed:
        print(f"static checks: findings in {len(failed)} files above; {summary}")
        return 1
    print(f"static checks: clang-tidy clean; {summary}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
