#!/usr/bin/env python3
"""The module import graph of each crate has no cycle and no upward import: every `crate::`,
`super::` path outside comments and test modules is an edge, and a module that uses an item
(not a submodule) of one of its ancestors imports upward (the crate root's re-exports aside:
`crate::Item` names the front door). Prints the cycles (strongly connected components) and the
upward imports, and exits 1 if there is either."""
import re, os, sys
from collections import defaultdict
def modules(crate_src):
    mods = {}
    for root, _, files in os.walk(crate_src):
        for f in files:
            if not f.endswith('.rs'): continue
            p = os.path.join(root, f)
            rel = os.path.relpath(p, crate_src)[:-3]
            parts = rel.split(os.sep)
            if parts[-1] in ('mod', 'lib', 'main'): parts = parts[:-1]
            mods['::'.join(parts)] = p
    return mods
def graph(crate_src):
    mods = modules(crate_src)
    g, up = defaultdict(set), []
    for m, p in mods.items():
        s = open(p).read()
        s = s.split('#[cfg(test)]')[0]  # tests may reach anywhere
        s = '\n'.join(l for l in s.split('\n') if not l.strip().startswith('//'))
        for use in re.findall(r'crate::([a-z_]+(?:::[a-z_]+)*)', s):
            segs = use.split('::')
            # the longest prefix that is a module
            for k in range(len(segs), 0, -1):
                cand = '::'.join(segs[:k])
                if cand in mods:
                    if cand != m and not m.startswith(cand + '::'):
                        g[m].add(cand)
                    elif cand != m:
                        up.append(f"{m} uses crate::{use} of its ancestor {cand}")
                    break
        parent = '::'.join(m.split('::')[:-1])
        for use in re.findall(r'\bsuper::(\{[^}]*\}|[A-Za-z_0-9]+)', s):
            # the first segment of each path: a sibling module (an edge) or an item (upward)
            firsts = [p.strip().split('::')[0] for p in use.strip('{}').split(',')] if use.startswith('{') else [use]
            for name in filter(None, firsts):
                cand = (parent + '::' + name) if parent else name
                if cand in mods:
                    if cand != m:
                        g[m].add(cand)
                elif name != 'self':
                    up.append(f"{m} uses super::{name} of {parent or 'the crate root'}")
    return mods, g, up
def cycles(g):
    # strongly connected components (Tarjan)
    idx, low, st, on, out, n = {}, {}, [], set(), [], [0]
    def sc(v):
        idx[v] = low[v] = n[0]; n[0] += 1; st.append(v); on.add(v)
        for w in g.get(v, ()):
            if w not in idx: sc(w); low[v] = min(low[v], low[w])
            elif w in on: low[v] = min(low[v], idx[w])
        if low[v] == idx[v]:
            comp = []
            while True:
                w = st.pop(); on.discard(w); comp.append(w)
                if w == v: break
            if len(comp) > 1: out.append(sorted(comp))
    sys.setrecursionlimit(10000)
    for v in list(g): 
        if v not in idx: sc(v)
    return out
found = False
root = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
for c in ['crates/wiper-core/src', 'crates/sweep/src']:
    mods, g, up = graph(os.path.join(root, c))
    cyc = cycles(g)
    found |= bool(cyc) or bool(up)
    print(f"{c}: {len(mods)} modules, {sum(len(v) for v in g.values())} imports, cycles: {cyc or 'none'}, upward imports: {len(up) or 'none'}")
    for u in up:
        print(f"  {u}")
sys.exit(1 if found else 0)
