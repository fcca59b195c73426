#!/usr/bin/env python3
"""Rewrite the code's citations of the old, out-of-tree SPEC.md into docs/physics.md
sections, and check that every citation of docs/physics.md resolves.

    python3 scripts/spec_citations.py            # rewrite in place, then check
    python3 scripts/spec_citations.py --dry-run  # show the rewrites and check the result, write nothing
    python3 scripts/spec_citations.py --check    # check only: exit 1 on any unresolved citation

physics.md keeps SPEC.md's section numbers (§n of physics.md = SPEC n), so a citation
"SPEC n", "SPEC n.m", "SPEC §n", "SPEC section n", "SPEC sections n-m" becomes
"physics.md §n" (a range keeps its range). A bare "SPEC 6" (the measurements) is sent to
the subsection a file is about where REFINE says so (measure/key_area.* -> §6.2, ...);
anything else keeps §6, which exists too.

--check fails (exit 1, one line per problem) on: a "physics.md §n" citation whose section
has no heading in docs/physics.md; a physics.md "Title" reference whose title matches no
heading; a "§n" inside docs/physics.md that does not exist; and any "SPEC" mention left,
since SPEC.md is not in the repository. Files: *.cpp, *.hpp, *.h, *.py, *.sh, *.md,
*.toml, *.cmake, *.in, CMakeLists.txt under the root, outside .git, data/, build*/, out/.
"""
from __future__ import annotations

import argparse
import fnmatch
import os
import re
import sys
from pathlib import Path

EXTS = (".cpp", ".hpp", ".h", ".py", ".sh", ".md", ".toml", ".cmake", ".in")
SKIP_DIRS = {".git", "data", "out", "__pycache__"}

NUM = r"\d+(?:\.\d+)*"
# SPEC n | SPEC n.m | SPEC §n | SPEC section n | SPEC sections n-m | SPEC.md n (a range may use - or –).
OLD = re.compile(rf"\bSPEC(?:\.md)?\s+(?:§\s*|sections?\s+)?({NUM})(?:\s*[-–]\s*({NUM}))?(?![\d.]*\d)")
# Unnumbered mentions, rewritten as they read.
PHRASES = [
    (re.compile(r"\bThe SPEC's baffles\b"), "The baffles of physics.md §1"),
    (re.compile(r"\bthe SPEC's baffles\b"), "the baffles of physics.md §1"),
    (re.compile(r"\bSPEC defaults\b"), "physics.md §1 defaults"),
    (re.compile(r"\bSPEC\.md\b"), "docs/physics.md"),
]
# A bare "SPEC 6" in these files (and, when given, on a line matching the pattern) means this subsection.
REFINE = [
    ("6", "measure/outlet_flow.*", None, "6.1"),
    ("6", "measure/key_area.*", None, "6.2"),
    ("6", "measure/annulus_area.*", None, "6.2"),
    ("6", "tests/regression/test_key_area_flow.cpp", None, "6.2"),
    ("6", "measure/bulk_packing.*", None, "6.3"),
    ("6", "measure/fields.*", None, "6.4"),
    ("6", "measure/columns.*", None, "6.5"),
    ("6", "measure/clogging.*", None, "6.6"),
    ("6", "measure/avalanche_stats.*", None, "6.6"),
    ("6", "study/clog_study.*", None, "6.6"),
    ("6", "measure/beverloo_fit.*", None, "6.7"),
    ("6", "scripts/hopperplot/sweep_figures.py", r"Beverloo", "6.7"),
    ("6", "scripts/hopperplot/figures.py", r"force_levels|force arch|arch 35", "6.4"),
    ("6", "scripts/hopperplot/figures.py", r"sector|key.area", "6.2"),
    ("6", "scripts/hopperplot/style.py", r"sigma|key area", "6.2"),
    ("6", "core/scene.hpp", r"[Cc]log", "6.6"),
    ("6", "tests/engines/test_box2d.cpp", r"[Cc]log", "6.6"),
]

NEW = re.compile(rf"physics\.md\s*§\s*({NUM})(?:\s*[-–]\s*({NUM}))?")
SELF = re.compile(rf"§\s*({NUM})(?:\s*[-–]\s*({NUM}))?")
TITLE = re.compile(r'physics\.md[`\])]*\s*[,(]?\s*"([^"]+)"')
HEADING = re.compile(rf"^#{{2,6}}\s+({NUM})\.?\s+(.+?)\s*$")
LEFT = re.compile(r"\bSPEC\b")


def source_files(root: Path, exclude: set[Path]) -> list[Path]:
    out = []
    for d, dirs, files in os.walk(root):
        dirs[:] = sorted(x for x in dirs if x not in SKIP_DIRS and not x.startswith("build"))
        for f in sorted(files):
            p = Path(d) / f
            if (f == "CMakeLists.txt" or f.endswith(EXTS)) and p.resolve() not in exclude:
                out.append(p)
    return out


def read(p: Path) -> str:
    return p.read_text(encoding="utf-8", errors="surrogateescape")


def sections(physics: Path) -> dict[str, str]:
    """Section number -> heading title, from the numbered headings of physics.md."""
    out = {}
    for line in read(physics).splitlines():
        m = HEADING.match(line)
        if m:
            out[m.group(1)] = m.group(2)
    return out


def refine(num: str, rel: str, line: str) -> str:
    for n, glob, pat, sub in REFINE:
        if n == num and fnmatch.fnmatch(rel, glob) and (pat is None or re.search(pat, line)):
            return sub
    return num


def rewrite_line(line: str, rel: str) -> str:
    for pat, rep in PHRASES:
        line = pat.sub(rep, line)

    def one(m: re.Match) -> str:
        a, b = m.group(1), m.group(2)
        if b:
            return f"physics.md §{a}-{b}"
        return f"physics.md §{refine(a, rel, line)}"

    return OLD.sub(one, line)


def missing(a: str, b: str | None, secs: dict[str, str]) -> list[str]:
    """The section numbers of a citation (a range of whole sections counts every one) not in secs."""
    wanted = [a] if not b else [a, b]
    if b and a.isdigit() and b.isdigit():
        wanted = [str(k) for k in range(int(a), int(b) + 1)]
    return [w for w in wanted if w not in secs]


def check(texts: dict[Path, str], root: Path, physics: Path, secs: dict[str, str]) -> list[str]:
    problems = []
    titles = [t.lower() for t in secs.values()]
    for p, text in texts.items():
        rel = p.relative_to(root).as_posix()
        for i, line in enumerate(text.splitlines(), 1):
            where = f"{rel}:{i}"
            for m in NEW.finditer(line):
                for w in missing(m.group(1), m.group(2), secs):
                    problems.append(f"{where}: '{m.group(0)}': docs/physics.md has no section {w}")
            for m in TITLE.finditer(line):
                if not any(m.group(1).lower() in t for t in titles):
                    problems.append(f"{where}: physics.md \"{m.group(1)}\": no heading of docs/physics.md says that")
            if p.resolve() == physics.resolve():
                for m in SELF.finditer(line):
                    for w in missing(m.group(1), m.group(2), secs):
                        problems.append(f"{where}: '{m.group(0)}': no section {w}")
            for m in LEFT.finditer(line):
                rest = line[m.start():m.start() + 40].rstrip()
                problems.append(f"{where}: '{rest}': a SPEC citation (SPEC.md is not in the repository)")
    return problems


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--root", default=str(Path(__file__).resolve().parent.parent), help="repository root")
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true", help="check only, write nothing")
    mode.add_argument("--dry-run", action="store_true", help="show the rewrites and check the result, write nothing")
    args = ap.parse_args()
    root = Path(args.root).resolve()
    physics = root / "docs" / "physics.md"
    if not physics.is_file():
        print(f"{physics}: not found", file=sys.stderr)
        return 2
    secs = sections(physics)
    if not secs:
        print(f"{physics}: no numbered headings ('## n. Title', '### n.m Title')", file=sys.stderr)
        return 2
    files = source_files(root, {Path(__file__).resolve()})
    texts = {p: read(p) for p in files}

    if not args.check:
        changed = 0
        for p, text in texts.items():
            rel = p.relative_to(root).as_posix()
            lines = text.split("\n")
            new = [rewrite_line(l, rel) for l in lines]
            for i, (a, b) in enumerate(zip(lines, new), 1):
                if a != b:
                    changed += 1
                    print(f"{rel}:{i}: {a.strip()}\n{' ' * (len(rel) + len(str(i)) + 2)}-> {b.strip()}")
            if new != lines:
                texts[p] = "\n".join(new)
                if not args.dry_run:
                    p.write_text(texts[p], encoding="utf-8", errors="surrogateescape")
        print(f"{changed} lines {'would change' if args.dry_run else 'changed'}")

    problems = check(texts, root, physics, secs)
    for line in problems:
        print(line)
    cited = sum(len(NEW.findall(t)) for t in texts.values())
    print(f"{cited} physics.md § citations in {len(texts)} files; sections {', '.join(secs)}; "
          f"{len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
