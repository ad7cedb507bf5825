#!/usr/bin/env python3
"""No panic path from the C interface's entry points: reads `objdump -dr` of a static library
(any architecture objdump knows), builds the call graph from every relocation and direct branch
inside each function (calls, tail calls, literal-pool and switch-table references, so a
function pointer taken is an edge too), and fails if a symbol of Rust's panic machinery is
reachable from one of the functions named.

  objdump -dr --no-show-raw-insn libflpec_control_c.a > dis.txt
  python3 .ci/no-panic-path.py dis.txt flpec_controller_on_sample flpec_controller_set ...
"""
import collections
import re
import sys

# Rust's panic entry points (v0 and legacy mangling both contain these words).
PANIC = re.compile(r"panic|unwrap_failed|expect_failed|slice_index|assert_failed|unreachable")
# The abort guard of an `extern "C"` function on an unwinding target: its landing pad calls
# this when something below unwinds, which needs a panic below, which the search would find.
GUARD = re.compile(r"panic_cannot_unwind")


def graph(path):
    edges = collections.defaultdict(set)
    functions = set()
    current = None
    for line in open(path, encoding="utf-8", errors="replace"):
        m = re.match(r"^[0-9a-f]+ <(.+)>:$", line)
        if m:
            current = m.group(1)
            functions.add(current)
            continue
        if current is None:
            continue
        m = re.search(r"\sR_\w+\s+([^\s+-]+)", line)
        if m:
            edges[current].add(m.group(1))
            continue
        m = re.search(r"\s(?:bl|blx|b|b\.w|call|callq|jmp|jmpq)\s+[0-9a-f]+ <([^>+]+)", line)
        if m and m.group(1) != current:
            edges[current].add(m.group(1))
    for f in edges:
        edges[f] = {g for g in edges[f] if not GUARD.search(g)}
    return edges, functions


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    edges, functions = graph(sys.argv[1])
    failed = False
    for root in sys.argv[2:]:
        if root not in functions:
            print(f"no-panic-path: {root} is not in {sys.argv[1]}")
            failed = True
            continue
        parent = {root: None}
        todo = [root]
        while todo:
            f = todo.pop()
            for g in edges.get(f, ()):
                if g not in parent:
                    parent[g] = f
                    todo.append(g)
        bad = sorted(s for s in parent if PANIC.search(s))
        if bad:
            failed = True
            for b in bad[:5]:
                chain = [b]
                while parent[chain[-1]] is not None:
                    chain.append(parent[chain[-1]])
                print(f"no-panic-path: {root} reaches {b}:\n  " + "\n  <- ".join(chain[1:]))
        else:
            print(f"no-panic-path: {root}: {len(parent)} functions reachable, no panic")
    sys.exit(1 if failed else 0)


main()
