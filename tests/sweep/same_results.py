"""same_results.py A B: two results.json files hold the same bits but for what names where and
how fast they ran (timing, the scene file's name and hash, the pile's path); exit 1 naming the
first key that differs. A resumed or relocated run must pass against an uninterrupted one."""
import json
import sys

IGNORED = {("timing",), ("scene", "source"), ("scene", "sha256"), ("fill", "pile_from")}


def diff(a, b, path=()):
    if path in IGNORED:
        return None
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                return ".".join(path + (k,)) + " missing on one side"
            d = diff(a[k], b[k], path + (k,))
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for k, (x, y) in enumerate(zip(a, b)):
            d = diff(x, y, path + (str(k),))
            if d:
                return d
        return None
    return None if a == b else f"{'.'.join(path)}: {str(a)[:80]} vs {str(b)[:80]}"


d = diff(*(json.load(open(p)) for p in sys.argv[1:3]))
if d:
    sys.exit(f"{sys.argv[1]} vs {sys.argv[2]}: {d}")
