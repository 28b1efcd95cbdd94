#!/usr/bin/env python3
"""Checks that the tree keeps its layering; exit 1 with one line per broken rule.

framework/ is nine sub-libraries, one folder and one CMake target each (hemiface_<sub>), in a
dependency order (LAYERS: what each may include). backends, measures, cli and python use them
as OUTSIDE says. The check reads every `#include "..."` of a project header in framework,
backends, measures, cli and python and says, for each that breaks a rule, the file and line,
the edge and the rule:

  framework/geometry/head_pose.h:18: includes framework/pose/face_model_3d.h: geometry may use util only

It also fails on a source file at framework/'s top level, on a sub-library whose CMakeLists
does not link exactly the hemiface_<sub> targets LAYERS allows, on backends or measures
linking a sub-library they may not use, on an include loop among the project's headers, and on
docs/development.md's layer table saying other than LAYERS.

usage: check_layers.py [SOURCE_DIR]   (default: the tree this script is in)
"""

import os
import re
import sys

# What each framework sub-library may include besides itself, in the order they build.
LAYERS = {
    'util': [],
    'geometry': ['util'],
    'stats': ['util', 'geometry'],
    'core': ['util', 'geometry'],
    'io': ['util', 'geometry', 'core'],
    'pose': ['util', 'geometry', 'stats', 'core'],
    'pipeline': ['util', 'stats', 'core', 'io', 'pose'],
    'phantom': ['util', 'geometry', 'pose'],
    'training': ['util', 'geometry', 'io', 'pose', 'phantom'],
}
ALL = list(LAYERS)

# The framework sub-libraries and the other top-level folders each folder outside framework may
# include. Trackers and measures never see the pose step, the pipeline, phantoms or training;
# a measure never sees a tracker.
OUTSIDE = {
    'backends': {'framework': ['util', 'geometry', 'stats', 'core', 'io'], 'folders': ['backends']},
    'measures': {'framework': ['util', 'geometry', 'core'], 'folders': ['measures']},
    'cli': {'framework': ALL, 'folders': ['backends', 'measures', 'cli']},
    'python': {'framework': ALL, 'folders': ['backends', 'measures', 'cli', 'python']},
}
CHECKED = ['framework'] + list(OUTSIDE)
SOURCE_SUFFIXES = ('.h', '.cc')
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def sources(root, folder):
    for current, dirs, files in os.walk(os.path.join(root, folder)):
        dirs[:] = sorted(dirs)
        for name in sorted(files):
            if name.endswith(SOURCE_SUFFIXES):
                yield os.path.relpath(os.path.join(current, name), root).replace(os.sep, '/')


def includes(root, path):
    """(line number, included path) of each include of a project header."""
    with open(os.path.join(root, path), encoding='utf-8') as f:
        for number, line in enumerate(f, 1):
            m = INCLUDE.match(line)
            if m and m.group(1).split('/')[0] in CHECKED:
                yield number, m.group(1)


def words(names):
    return ', '.join(names) if names else 'nothing'


def include_errors(root):
    errors = []
    graph = {}
    for folder in CHECKED:
        for path in sources(root, folder):
            parts = path.split('/')
            if folder == 'framework' and len(parts) == 2:
                errors.append(f'{path}: a source file at framework/\'s top level: it belongs in one of '
                              f'its sub-libraries ({words(ALL)})')
                continue
            if folder == 'framework' and parts[1] not in LAYERS:
                errors.append(f'{path}: framework/{parts[1]} is no sub-library; known: {words(ALL)}')
                continue
            graph[path] = []
            for number, target in includes(root, path):
                graph[path].append(target)
                rule = edge_rule(folder, parts, target.split('/'))
                if rule:
                    errors.append(f'{path}:{number}: includes {target}: {rule}')
    errors.extend(loop_errors(graph))
    return errors


def edge_rule(folder, parts, target):
    """The rule an include from `parts` to `target` breaks, or None."""
    if folder == 'framework':
        sub = parts[1]
        if target[0] != 'framework':
            return f'framework may include only framework (not {target[0]})'
        if len(target) < 3:
            return f'framework/{target[-1]} is no sub-library header'
        if target[1] != sub and target[1] not in LAYERS[sub]:
            return f'{sub} may use {words(LAYERS[sub])} only'
        return None
    allowed = OUTSIDE[folder]
    if target[0] == 'framework':
        if len(target) < 3 or target[1] not in allowed['framework']:
            return f'{folder} may use framework/{{{words(allowed["framework"])}}} only'
        return None
    if target[0] not in allowed['folders']:
        return f'{folder} may include {words(["framework"] + allowed["folders"])} only'
    return None


def loop_errors(graph):
    """One line per include loop among the project's sources, naming its files in order."""
    errors, state, stack = [], {}, []

    def visit(node):
        state[node] = 'open'
        stack.append(node)
        for target in graph.get(node, []):
            if state.get(target) == 'open':
                loop = stack[stack.index(target):] + [target]
                errors.append(f'{node}: an include loop: {" -> ".join(loop)}')
            elif target in graph and target not in state:
                visit(target)
        stack.pop()
        state[node] = 'done'

    for node in sorted(graph):
        if node not in state:
            visit(node)
    return errors


LINKED = re.compile(r'\bhemiface_(\w+)')


def linked_subs(path):
    """The framework sub-libraries a CMakeLists links, by the hemiface_<sub> names it says
    outside its NAME lines and comments."""
    found = set()
    with open(path, encoding='utf-8') as f:
        for line in f:
            line = line.split('#', 1)[0]
            if re.match(r'\s*NAME\b', line):
                continue
            found.update(m for m in LINKED.findall(line) if m in LAYERS)
    return found


def cmake_errors(root):
    errors = []
    for sub, allowed in LAYERS.items():
        path = os.path.join(root, 'framework', sub, 'CMakeLists.txt')
        if not os.path.exists(path):
            errors.append(f'framework/{sub}/CMakeLists.txt: missing (each sub-library is one target)')
            continue
        linked = linked_subs(path) - {sub}
        if linked != set(allowed):
            errors.append(f'framework/{sub}/CMakeLists.txt: links {words(sorted(linked))}; '
                          f'{sub} must link exactly {words(sorted(allowed))}')
    for folder in ('backends', 'measures'):
        path = os.path.join(root, folder, 'CMakeLists.txt')
        extra = linked_subs(path) - set(OUTSIDE[folder]['framework'])
        if extra:
            errors.append(f'{folder}/CMakeLists.txt: links {words(sorted(extra))}; '
                          f'{folder} may use {words(OUTSIDE[folder]["framework"])} only')
    return errors


TABLE_ROW = re.compile(r'^\|\s*`?(\w+)`?\s*\|.*\|\s*([^|]*)\|\s*$')


def doc_errors(root):
    """docs/development.md's table of sub-libraries: a row per sub-library whose last cell
    lists what it may use ('—' for nothing), as LAYERS says."""
    path = os.path.join(root, 'docs', 'development.md')
    rows = {}
    with open(path, encoding='utf-8') as f:
        for line in f:
            m = TABLE_ROW.match(line)
            if m and m.group(1) in LAYERS:
                rows[m.group(1)] = sorted(re.findall(r'\w+', m.group(2)))
    errors = []
    for sub, allowed in LAYERS.items():
        if rows.get(sub) != sorted(allowed):
            errors.append(f'docs/development.md: the layer table says {sub} may use '
                          f'{words(rows.get(sub, ["(no row)"]))}; the rule is {words(allowed)}')
    return errors


def main(argv):
    root = argv[1] if len(argv) > 1 else os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    errors = include_errors(root) + cmake_errors(root) + doc_errors(root)
    for line in errors:
        print(line)
    if errors:
        print(f'{len(errors)} layering rule(s) broken')
        return 1
    print('layering: every include and link follows the dependency order')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
