"""Fails when a source file of core/ or server/ is longer than 600 lines.

Small files with one job are the project's rule (docs/STYLE in the brief); functions are
held to about 100 lines by clang-tidy's readability-function-size (.clang-tidy). This
check covers what clang-tidy does not: the length of whole files.

Usage: check_source_sizes.py [--max-lines N] DIRECTORY...
"""

import argparse
import pathlib
import sys

SOURCE_SUFFIXES = {".h", ".cc"}


def long_files(directories, max_lines):
    found = []
    for directory in directories:
        for path in sorted(pathlib.Path(directory).rglob("*")):
            if path.suffix in SOURCE_SUFFIXES and path.is_file():
                lines = path.read_text().count("\n")
                if lines > max_lines:
                    found.append((str(path), lines))
    return found


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--max-lines", type=int, default=600)
    parser.add_argument("directories", nargs="+")
    arguments = parser.parse_args()
    missing = [d for d in arguments.directories if not pathlib.Path(d).is_dir()]
    if missing:
        print(f"no such directory: {', '.join(missing)}", file=sys.stderr)
        return 2
    found = long_files(arguments.directories, arguments.max_lines)
    for path, lines in found:
        print(f"{path}: {lines} lines (at most {arguments.max_lines})")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
