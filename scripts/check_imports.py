#!/usr/bin/env python3
"""The module import graph of each crate has no cycle: every `crate::`, `super::` path outside
comments and test modules is an edge (a child's use of its parent's items is not counted).
Prints the cycles (strongly connected components) and exits 1 if there is one."""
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
    g = defaultdict(set)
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
                    break
        for use in re.findall(r'\bsuper::([a-z_]+)', s):
            parent = '::'.join(m.split('::')[:-1])
            cand = (parent + '::' + use) if parent else use
            if cand in mods and cand != m:
                g[m].add(cand)
    return mods, g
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
    mods, g = graph(os.path.join(root, c))
    cyc = cycles(g)
    found |= bool(cyc)
    print(f"{c}: {len(mods)} modules, {sum(len(v) for v in g.values())} imports, cycles: {cyc or 'none'}")
sys.exit(1 if found else 0)
