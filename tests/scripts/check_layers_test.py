"""tests/scripts/check_layers.py: the tree keeps its layering, and each rule, broken on
purpose in a small fixture tree (never in the real one), is reported with the file, the edge
and the rule."""

import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import check_layers  # noqa: E402


def run(root):
    result = subprocess.run([sys.executable, os.path.join(HERE, 'check_layers.py'), str(root)],
                            capture_output=True, text=True)
    return result.returncode, result.stdout.splitlines()


def write(root, path, text):
    full = os.path.join(root, path)
    os.makedirs(os.path.dirname(full), exist_ok=True)
    with open(full, 'w', encoding='utf-8') as f:
        f.write(text)


@pytest.fixture
def tree(tmp_path):
    """A tree that keeps every rule: each sub-library with one header including what it may,
    its CMakeLists linking exactly that, and the doc's table."""
    rows = []
    for sub, allowed in check_layers.LAYERS.items():
        text = ''.join(f'#include "framework/{dep}/{dep}.h"\n' for dep in allowed)
        write(tmp_path, f'framework/{sub}/{sub}.h', '#pragma once\n' + text)
        links = ' '.join(f'hemiface_{dep}' for dep in allowed)
        write(tmp_path, f'framework/{sub}/CMakeLists.txt',
              f'hemiface_add_library(\n  NAME hemiface_{sub}\n  SRCS {sub}.cc\n  PUBLIC_LINK {links}\n)\n')
        rows.append(f'| {sub} | files | {", ".join(allowed) or "—"} |')
    write(tmp_path, 'docs/development.md', '| target | holds | may use |\n|---|---|---|\n' + '\n'.join(rows) + '\n')
    write(tmp_path, 'backends/CMakeLists.txt', 'target_link_libraries(x PUBLIC hemiface_core hemiface_io)\n')
    write(tmp_path, 'measures/CMakeLists.txt', 'target_link_libraries(x PUBLIC hemiface_core)\n')
    write(tmp_path, 'backends/dlib/tracker.cc', '#include "framework/io/io.h"\n#include "backends/dlib/tracker.h"\n')
    write(tmp_path, 'backends/dlib/tracker.h', '#pragma once\n#include "framework/core/core.h"\n')
    write(tmp_path, 'measures/m.cc', '#include "framework/core/core.h"\n#include <vector>\n')
    write(tmp_path, 'cli/main.cc', '#include "framework/training/training.h"\n#include "backends/dlib/tracker.h"\n'
                                   '#include "measures/m.h"\n')
    return tmp_path


def test_the_tree_keeps_its_layering():
    code, lines = run(SOURCE_DIR)
    assert code == 0, '\n'.join(lines)


def test_the_fixture_keeps_every_rule(tree):
    assert run(tree) == (0, ['layering: every include and link follows the dependency order'])


def test_a_wrong_way_include_names_the_file_the_edge_and_the_rule(tree):
    write(tree, 'framework/geometry/head_pose.h', '#pragma once\n#include "framework/util/util.h"\n'
                                                  '#include "framework/pose/face_model_3d.h"\n')
    code, lines = run(tree)
    assert code == 1
    assert lines == ['framework/geometry/head_pose.h:3: includes framework/pose/face_model_3d.h: '
                     'geometry may use util only', '1 layering rule(s) broken']


def test_a_backend_that_reaches_the_pose_step(tree):
    write(tree, 'backends/dlib/tracker.cc', '#include "framework/pose/pose.h"\n')
    code, lines = run(tree)
    assert code == 1
    assert lines[0] == ('backends/dlib/tracker.cc:1: includes framework/pose/pose.h: '
                        'backends may use framework/{util, geometry, stats, core, io} only')


def test_a_measure_that_includes_a_tracker(tree):
    write(tree, 'measures/m.cc', '#include "backends/dlib/tracker.h"\n')
    code, lines = run(tree)
    assert code == 1
    assert lines[0] == 'measures/m.cc:1: includes backends/dlib/tracker.h: measures may include framework, measures only'


def test_framework_that_includes_the_cli(tree):
    write(tree, 'framework/pipeline/run.cc', '#include "cli/main.h"\n')
    code, lines = run(tree)
    assert lines[0] == 'framework/pipeline/run.cc:1: includes cli/main.h: framework may include only framework (not cli)'


def test_an_include_loop(tree):
    write(tree, 'framework/pose/a.h', '#pragma once\n#include "framework/pose/b.h"\n')
    write(tree, 'framework/pose/b.h', '#pragma once\n#include "framework/pose/a.h"\n')
    code, lines = run(tree)
    assert code == 1
    assert lines[0] == ('framework/pose/b.h: an include loop: framework/pose/a.h -> framework/pose/b.h -> '
                        'framework/pose/a.h')


def test_a_source_file_at_frameworks_top_level(tree):
    write(tree, 'framework/statistics.h', '#pragma once\n')
    code, lines = run(tree)
    assert code == 1
    assert lines[0].startswith("framework/statistics.h: a source file at framework/'s top level")


def test_a_sub_library_that_links_more_than_it_may(tree):
    write(tree, 'framework/geometry/CMakeLists.txt', 'hemiface_add_library(NAME hemiface_geometry\n'
                                                     '  PUBLIC_LINK hemiface_util hemiface_pose)\n')
    code, lines = run(tree)
    assert code == 1
    assert lines[0] == 'framework/geometry/CMakeLists.txt: links pose, util; geometry must link exactly util'


def test_a_sub_library_that_links_less_than_its_table(tree):
    write(tree, 'framework/io/CMakeLists.txt', 'hemiface_add_library(NAME hemiface_io PUBLIC_LINK hemiface_util)\n')
    code, lines = run(tree)
    assert lines[0] == 'framework/io/CMakeLists.txt: links util; io must link exactly core, geometry, util'


def test_a_backend_target_that_links_the_pipeline(tree):
    write(tree, 'backends/CMakeLists.txt', 'target_link_libraries(x PUBLIC hemiface_core hemiface_pipeline)\n')
    code, lines = run(tree)
    assert lines[0] == ('backends/CMakeLists.txt: links pipeline; backends may use util, geometry, stats, core, io only')


def test_the_docs_table_out_of_step(tree):
    path = os.path.join(tree, 'docs', 'development.md')
    with open(path, encoding='utf-8') as f:
        text = f.read()
    write(tree, 'docs/development.md', text.replace('| stats | files | util, geometry |', '| stats | files | util |'))
    code, lines = run(tree)
    assert lines[0] == 'docs/development.md: the layer table says stats may use util; the rule is util, geometry'
