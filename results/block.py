"""Replaces the body of a marked block (`<!-- begin:NAME` … `<!-- end:NAME -->`) in a
Markdown file with standard input, or with --check fails (exit 1) if the body differs.

    bash results/channel/table.sh | python3 results/block.py results/channel/README.md runs [--check]
"""

import sys


def main(path, name, check):
    body = sys.stdin.read()
    text = open(path).read()
    start = text.index("-->", text.index(f"<!-- begin:{name}")) + 3
    stop = text.index(f"<!-- end:{name} -->")
    new = text[:start] + "\n" + body + text[stop:]
    if check:
        if new != text:
            sys.exit(f"{path}: block {name} is stale; run bash results/experiments.sh")
        return
    open(path, "w").write(new)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], "--check" in sys.argv[3:])
