#!/usr/bin/python3
"""tests/layout/check_doc_paths.py - a document names only files and folders that exist: every
`path` in backticks that looks like a repository path (contains a '/' or ends in a source
extension) must exist under SOURCE_ROOT; a `file.c:function` reference must also find the
function's name in that file; every other `identifier_with_underscores` (a function, type or
constant the page names) must occur in some .c/.h file of the tree. Exits 1 listing what is missing, or when the document names
fewer than 20 paths (then it is not the architecture page).
Usage: check_doc_paths.py SOURCE_ROOT DOC
"""
import os
import re
import sys

TICK = re.compile(r'`([^`\s]+)`')
IDENT = re.compile(r'^[A-Za-z][A-Za-z0-9]*_[A-Za-z0-9_]+$')
EXT = ('.c', '.h', '.py', '.md', '.build', '.sh', '.js', '.html', '.scd', '.service', '.conf')


def main():
    root, doc = sys.argv[1], sys.argv[2]
    with open(doc, encoding='utf-8') as f:
        text = f.read()
    missing, n = [], 0
    code = []
    for top in ('num', 'dsp', 'formats', 'proto', 'net', 'daemon', 'hub', 'client'):
        for d, _, fs in os.walk(os.path.join(root, top)):
            for f in fs:
                if f.endswith(('.c', '.h')):
                    with open(os.path.join(d, f), encoding='utf-8', errors='replace') as fh:
                        code.append(fh.read())
    code = '\n'.join(code)
    for tok in TICK.findall(text):
        if IDENT.match(tok):
            n += 1
            if not re.search(r'\b%s\b' % re.escape(tok), code):
                missing.append('%s: names %s, which no source file has' % (doc, tok))
            continue
        path, _, func = tok.partition(':')
        path = path.rstrip('/').rstrip(',.')
        if not ('/' in path or path.endswith(EXT)) or path.startswith(('tcp:', 'ipc:', 'http')):
            continue
        if any(c in path for c in '<>*{}()'):
            continue
        n += 1
        full = os.path.join(root, path)
        if not os.path.exists(full):
            missing.append('%s: names %s, which does not exist' % (doc, path))
        elif func and os.path.isfile(full):
            func = func.rstrip('()')
            with open(full, encoding='utf-8', errors='replace') as f:
                if not re.search(r'\b%s\b' % re.escape(func), f.read()):
                    missing.append('%s: names %s in %s, which is not there' % (doc, func, path))
    for m in missing:
        print(m)
    print('%d paths named, %d missing' % (n, len(missing)))
    return 1 if missing or n < 20 else 0


if __name__ == '__main__':
    sys.exit(main())
