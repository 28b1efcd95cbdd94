#!/usr/bin/env python3
"""Checks the documentation's cross references; exit 1 with one line per broken one.

- Every relative Markdown link and image, `[text](path)` or `[text](path#anchor)`, in every
  .md file of the tree resolves to a file, and an anchor to a heading of the target (GitHub's
  slugs: lower case, punctuation dropped, spaces to hyphens).
- Every path `docs/NAME.md` or `docs/images/NAME.png` named in the sources, scripts, tests and
  benchmarks exists.
- Every README section named in them (`README "Speed"`, `(README, Speed)`,
  `README.md, 'Speed'`) is a heading of README.md.

usage: check_doc_links.py [SOURCE_DIR]   (default: the tree this script is in)
"""

import os
import re
import sys

SKIP_DIRS = {'.git', 'node_modules', 'regressions', 'corpus'}
SOURCE_SUFFIXES = ('.cc', '.h', '.sh', '.py', '.js', '.md', '.txt', '.cmake', '.html', '.css')


def walk(root):
    for folder, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d not in SKIP_DIRS and not d.startswith('build'))
        for name in sorted(files):
            yield os.path.join(folder, name)


def without_code(text):
    """The text with fenced code blocks and inline code spans blanked (line numbers kept)."""
    lines = []
    fenced = False
    for line in text.split('\n'):
        if line.lstrip().startswith('```'):
            fenced = not fenced
            lines.append('')
        elif fenced:
            lines.append('')
        else:
            lines.append(re.sub(r'`[^`]*`', lambda m: ' ' * len(m.group(0)), line))
    return lines


def slug(heading):
    text = heading.strip().lower().replace('`', '')
    text = re.sub(r'[^\w\- ]', '', text)
    return text.replace(' ', '-')


def anchors(path, cache={}):
    if path not in cache:
        found = set()
        counts = {}
        fenced = False
        with open(path, encoding='utf-8') as f:
            for line in f:
                if line.lstrip().startswith('```'):
                    fenced = not fenced
                m = None if fenced else re.match(r'#{1,6}\s+(.*?)\s*#*\s*$', line)
                if m:
                    base = slug(m.group(1))
                    n = counts.get(base, 0)
                    counts[base] = n + 1
                    found.add(base if n == 0 else '%s-%d' % (base, n))
        cache[path] = found
    return cache[path]


def headings(path):
    with open(path, encoding='utf-8') as f:
        return [m.group(1).replace('`', '') for m in (re.match(r'#{1,6}\s+(.*?)\s*$', l) for l in f) if m]


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), '..', '..'))
    problems = []
    links = 0
    readme_headings = headings(os.path.join(root, 'README.md'))
    for path in walk(root):
        rel = os.path.relpath(path, root)
        if rel == os.path.join("tests", "scripts", "check_doc_links.py"):
            continue
        if not path.endswith(SOURCE_SUFFIXES) and os.path.basename(path) != 'CMakeLists.txt':
            continue
        try:
            with open(path, encoding='utf-8') as f:
                text = f.read()
        except UnicodeDecodeError:
            continue
        if path.endswith('.md'):
            for number, line in enumerate(without_code(text), 1):
                for m in re.finditer(r'!?\[[^\]]*\]\(([^)\s]+)(?:\s+"[^"]*")?\)', line):
                    target = m.group(1)
                    if re.match(r'[a-z]+:', target):
                        continue
                    links += 1
                    file_part, _, anchor = target.partition('#')
                    resolved = os.path.normpath(os.path.join(os.path.dirname(path), file_part)) if file_part else path
                    if not os.path.exists(resolved):
                        problems.append('%s:%d: %s: no such file' % (rel, number, target))
                    elif anchor and resolved.endswith('.md') and anchor not in anchors(resolved):
                        problems.append('%s:%d: %s: no heading with that anchor in %s' %
                                        (rel, number, target, os.path.relpath(resolved, root)))
        for number, line in enumerate(text.split('\n'), 1):
            for m in re.finditer(r'(?<![\w./-])(docs/(?:images/)?[\w.-]+\.(?:md|png))', line):
                links += 1
                if not os.path.exists(os.path.join(root, m.group(1))):
                    problems.append('%s:%d: %s: no such file' % (rel, number, m.group(1)))
            # The top README's sections; bench/README.md and other folders' are not checked.
            sections = re.findall(r'(?<![\w/.-])README(?:\.md)?(?:\'s)?,? ["\']([^"\']+)["\']', line)
            sections += re.findall(r'(?<![\w/.-])\(README, ([A-Z][^)":]*)', line)
            for section in sections:
                links += 1
                if not any(section.strip() in h for h in readme_headings):
                    problems.append('%s:%d: README section "%s": no such heading in README.md' % (rel, number, section))
    for problem in problems:
        print(problem)
    print('%d references checked, %d broken' % (links, len(problems)))
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
