#!/usr/bin/env python3
"""The house rules of the Rust sources: no file over 400 lines and no function over 100 lines
(a function's lines from its `fn` to its closing brace, its doc comment not counted). Reads every
`.rs` file under crates/ (sources, tests, benches, examples), prints what breaks a rule, and
exits 1 if anything does. Brace counting skips strings, chars and comments."""
import os, re, sys

MAX_FILE, MAX_FN = 400, 100
root = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')

def strip(src):
    """The source with string, char and comment contents blanked (newlines kept)."""
    out, i, n = [], 0, len(src)
    while i < n:
        c = src[i]
        if src.startswith('//', i):
            j = src.find('\n', i)
            j = n if j < 0 else j
            out.append(' ' * (j - i)); i = j
        elif src.startswith('/*', i):
            j = src.find('*/', i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r'[^\n]', ' ', src[i:j])); i = j
        elif c == 'r' and re.match(r'r#*"', src[i:i + 8]) and (i == 0 or not (src[i - 1].isalnum() or src[i - 1] == '_')):
            m = re.match(r'r(#*)"', src[i:])
            end = '"' + m.group(1)
            j = src.find(end, i + len(m.group(0)))
            j = n if j < 0 else j + len(end)
            out.append(re.sub(r'[^\n]', ' ', src[i:j])); i = j
        elif c == '"':
            j = i + 1
            while j < n and src[j] != '"':
                j += 2 if src[j] == '\\' else 1
            out.append(re.sub(r'[^\n]', ' ', src[i:j + 1])); i = j + 1
        elif c == "'" and re.match(r"'(\\.|[^\\'])'", src[i:i + 4] + '   ') and not re.match(r"'[a-zA-Z_][a-zA-Z0-9_]*[^']", src[i:i + 3]):
            m = re.match(r"'(\\[^']*|[^\\'])'", src[i:])
            j = i + (len(m.group(0)) if m else 1)
            out.append(' ' * (j - i)); i = j
        else:
            out.append(c); i += 1
    return ''.join(out)

def functions(src):
    """(name, first line, last line) of every fn with a body."""
    s = strip(src)
    found = []
    for m in re.finditer(r'\bfn\s+([A-Za-z_][A-Za-z0-9_]*)', s):
        # the body: the first `{` at depth 0 of parentheses after the signature, unless a `;` comes first
        i, depth = m.end(), 0
        while i < len(s):
            ch = s[i]
            if ch in '(<[':
                depth += 1
            elif ch in ')>]':
                depth = max(0, depth - 1) if ch != '>' or s[i - 1] != '-' else depth
            elif ch == ';' and depth == 0:
                i = -1; break
            elif ch == '{' and depth == 0:
                break
            i += 1
        if i < 0 or i >= len(s):
            continue
        b, k = 0, i
        while k < len(s):
            if s[k] == '{': b += 1
            elif s[k] == '}':
                b -= 1
                if b == 0: break
            k += 1
        first = s.count('\n', 0, m.start()) + 1
        found.append((m.group(1), first, s.count('\n', 0, k) + 1))
    return found

bad = []
for base, _, files in os.walk(os.path.join(root, 'crates')):
    if '/target' in base:
        continue
    for f in sorted(files):
        if not f.endswith('.rs'):
            continue
        p = os.path.join(base, f)
        rel = os.path.relpath(p, root)
        src = open(p).read()
        lines = src.count('\n')
        if lines > MAX_FILE:
            bad.append(f'{rel}: {lines} lines (at most {MAX_FILE})')
        for name, a, b in functions(src):
            if b - a + 1 > MAX_FN:
                bad.append(f'{rel}:{a}: fn {name} is {b - a + 1} lines (at most {MAX_FN})')
for b in bad:
    print(b)
print(f'house rules: {len(bad)} breaches' if bad else 'house rules: every file within 400 lines, every function within 100')
sys.exit(1 if bad else 0)
