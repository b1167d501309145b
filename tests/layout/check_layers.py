#!/usr/bin/python3
"""tests/layout/check_layers.py - the house's floors (DESIGN.md section 2, doc/ARCHITECTURE.md):

1. includes run downward only: a file may include its own folder and the floors below it
      num (0)  <  dsp, formats (1)  <  proto (2)  <  net (3)  <  daemon, hub, client (4)
   (two folders on one floor do not include each other); config.h (generated) anywhere;
2. no include circle between two files (a header that includes, directly or not, a header that
   includes it);
3. no call circle between two files: from the built objects (nm), file A calls into file B and
   B (directly or through others) back into A.
Prints every offence as "file: what" and exits 1 when there is any.
Usage: check_layers.py SOURCE_ROOT BUILD_ROOT
"""
import os
import re
import subprocess
import sys

FLOOR = {'num': 0, 'dsp': 1, 'formats': 1, 'proto': 2, 'net': 3, 'daemon': 4, 'hub': 4, 'client': 4}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def sources(root):
    for top in FLOOR:
        for d, _, files in os.walk(os.path.join(root, top)):
            for f in files:
                if f.endswith(('.c', '.h')):
                    yield os.path.relpath(os.path.join(d, f), root)


def sccs(graph):
    """Strongly connected components of more than one node (Tarjan, iterative)."""
    index, low, on, stack, out, counter = {}, {}, set(), [], [], [0]
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = counter[0]
        counter[0] += 1
        stack.append(start)
        on.add(start)
        while work:
            v, it = work[-1]
            nxt = next(it, None)
            if nxt is not None:
                if nxt not in graph:
                    continue
                if nxt not in index:
                    index[nxt] = low[nxt] = counter[0]
                    counter[0] += 1
                    stack.append(nxt)
                    on.add(nxt)
                    work.append((nxt, iter(sorted(graph[nxt]))))
                elif nxt in on:
                    low[v] = min(low[v], index[nxt])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    out.append(sorted(comp))
    return out


def main():
    root, build = sys.argv[1], sys.argv[2]
    bad = []
    files = sorted(sources(root))
    incl = {}
    for f in files:
        with open(os.path.join(root, f), encoding='utf-8', errors='replace') as fh:
            incs = INCLUDE.findall(fh.read())
        incl[f] = incs
        top = f.split('/')[0]
        for inc in incs:
            if inc == 'config.h':
                continue
            itop = inc.split('/')[0]
            if itop not in FLOOR:
                bad.append('%s: includes "%s", outside the floors' % (f, inc))
            elif itop != top and FLOOR[itop] >= FLOOR[top]:
                bad.append('%s: includes "%s": %s (floor %d) may include only lower floors than '
                           'its own (%d)' % (f, inc, top, FLOOR[top], FLOOR[itop], FLOOR[top]))
    graph = {}
    for f, incs in incl.items():
        for inc in incs:
            if inc != 'config.h':
                graph.setdefault(f, set()).add(inc)
                graph.setdefault(inc, set())
    for comp in sccs(graph):
        bad.append('%s: include circle between %s' % (comp[0], ', '.join(comp)))

    # calls, from the objects meson built: <target>.p/<path with / as _>.c.o
    defs, uses = {}, {}
    objs = []
    for d, _, fs in os.walk(build):
        rel = os.path.relpath(d, build)
        if rel.split(os.sep)[0] not in FLOOR or not rel.endswith('.p'):
            continue
        for f in fs:
            if f.endswith('.c.o'):
                objs.append((os.path.dirname(rel).replace(os.sep, '/'), os.path.join(d, f), f[:-2]))
    # meson names an object after its source's path from the target's folder, '/' made '_'
    # (client/mocap-clean.p/clean_clean_out.c.o is client/clean/clean_out.c)
    mangled = {}
    for tdir, _, _ in objs:
        if tdir not in mangled:
            mangled[tdir] = {os.path.relpath(f, tdir).replace('/', '_'): f
                             for f in incl if f.startswith(tdir + '/')}
    ours = 0
    for tdir, obj, cname in objs:
        src = mangled[tdir].get(cname)
        if src is None:  # compiled from another folder (e.g. a test's helper): skip
            continue
        ours += 1
        out = subprocess.run(['nm', obj], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            parts = line.split()
            if len(parts) == 3 and parts[1] in 'TDBRC':
                defs.setdefault(parts[2], set()).add(src)
            elif len(parts) == 2 and parts[0] == 'U':
                uses.setdefault(src, set()).add(parts[1])
    calls = {}
    for src, syms in uses.items():
        calls.setdefault(src, set())
        for s in syms:
            d = defs.get(s, set())
            if len(d) == 1 and s != 'main':
                (t,) = d
                if t != src:
                    calls[src].add(t)
                    calls.setdefault(t, set())
    for comp in sccs(calls):
        bad.append('%s: call circle between %s' % (comp[0], ', '.join(comp)))
    if not objs:
        bad.append('%s: no objects found (build first)' % build)
    for b in bad:
        print(b)
    print('%d files, %d objects (%d of them compiled from these files): %d offences'
          % (len(files), len(objs), ours, len(bad)))
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
