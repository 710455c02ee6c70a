"""Marked blocks in Markdown files (`<!-- begin:NAME` … `<!-- end:NAME -->`): what the
scripts under results/ write their tables into, and what their checks read back.

    bash results/channel/table.sh | python3 results/block.py results/channel/README.md runs [--check]

replaces the block's body with standard input, or with --check fails (exit 1) if it differs.
With --whole, standard input is the whole block, its markers included (a begin marker that
names the commit and machine it was measured on, as the timing scripts write).
"""

import sys


def span(path, name):
    """The file's text and where block NAME's body starts and stops (exit 1 if it has none)."""
    text = open(path).read()
    begin, end = text.find(f"<!-- begin:{name}"), text.find(f"<!-- end:{name} -->")
    if begin < 0 or end < begin:
        sys.exit(f"{path}: no block {name} (<!-- begin:{name} … --> … <!-- end:{name} -->)")
    return text, text.index("-->", begin) + 3, end


def body(path, name):
    """The block's body: the text between its two markers."""
    text, start, stop = span(path, name)
    return text[start:stop]


def write(path, name, new_body):
    """Replaces the block's body (a newline after the begin marker, then `new_body`)."""
    text, start, stop = span(path, name)
    open(path, "w").write(text[:start] + "\n" + new_body + text[stop:])


def write_whole(path, name, block):
    """Replaces block NAME, its markers included, with `block`, which brings its own."""
    text, _, stop = span(path, name)
    start = text.index(f"<!-- begin:{name}")
    stop += len(f"<!-- end:{name} -->")
    open(path, "w").write(text[:start] + block.rstrip("\n") + text[stop:])


def stale(path, name):
    sys.exit(f"{path}: block {name} is stale; run bash results/experiments.sh")


if __name__ == "__main__":
    path, name, check = sys.argv[1], sys.argv[2], "--check" in sys.argv[3:]
    new = sys.stdin.read()
    if "--whole" in sys.argv[3:]:
        write_whole(path, name, new)
    elif not check:
        write(path, name, new)
    elif body(path, name) != "\n" + new:
        stale(path, name)
