#!/usr/bin/python3
"""A field added to a DDS message and not to every conversion fails to build (drivers/dds/field_count.hpp).

Copies of drivers/dds/idl (and of messages.hpp, where the case adds the field to the value type too) go to a
folder in the build tree; idlc compiles the copies there, and the real messages.cpp, json.cpp and received.cpp
are compiled (-fsyntax-only) against the copies' headers. Unchanged copies must compile (the harness is sound);
with a field added, each translation unit must fail with the static_assert that names what to do.
Usage: message_fields_build_test.py --cxx C++ --idlc IDLC --source SOURCE_DIR --work BUILD_SUBDIR [--include DIRS]
"""
import argparse
import concurrent.futures
import pathlib
import shutil
import subprocess
import sys
import unittest

parser = argparse.ArgumentParser()
parser.add_argument('--cxx', required=True)
parser.add_argument('--idlc', required=True)
parser.add_argument('--source', required=True, type=pathlib.Path)
parser.add_argument('--work', required=True, type=pathlib.Path)
parser.add_argument('--include', default='', help="';'-separated system include folders (Cyclone DDS, JSON)")
args, rest = parser.parse_known_args()

IDL_FILES = ['std_msgs_header.idl', 'grconv_grasps.idl', 'grconv_robot.idl']  # what messages.hpp includes
MIRRORS = 'drivers/dds/messages.hpp'
UNITS = ['drivers/dds/messages.cpp', 'drivers/dds/json.cpp', 'drivers/dds/received.cpp']


def edit(path, anchor, line):
    """Inserts `line` after the line that ends `anchor`, which must occur once (no edit goes unnoticed)."""
    text = path.read_text()
    if text.count(anchor) != 1:
        raise AssertionError(f'{path.name}: {anchor!r} occurs {text.count(anchor)} times, not once')
    end = text.index('\n', text.index(anchor) + len(anchor)) + 1
    path.write_text(text[:end] + line + text[end:])


def prepare(case, idl_edits=(), mirror_edits=()):
    """Returns the include folders of a copy of the IDL (compiled by idlc) and of messages.hpp, edited."""
    root = args.work / case
    shutil.rmtree(root, ignore_errors=True)
    idl, gen, overlay = root / 'idl', root / 'generated', root / 'overlay'
    for d in (idl, gen, overlay / 'drivers/dds'):
        d.mkdir(parents=True)
    for name in IDL_FILES:
        shutil.copy(args.source / 'drivers/dds/idl' / name, idl / name)
    shutil.copy(args.source / MIRRORS, overlay / MIRRORS)
    for name, anchor, added in idl_edits:
        edit(idl / name, anchor, added)
    for anchor, added in mirror_edits:
        edit(overlay / MIRRORS, anchor, added)
    for name in IDL_FILES:
        subprocess.run([args.idlc, '-Wno-implicit-extensibility', '-I', str(idl), '-o', str(gen), str(idl / name)],
                       check=True, capture_output=True)
    return [overlay, gen]


def compile_all(includes, units=UNITS):
    """rc and diagnostics of each unit, compiled against `includes` first (the overlay hides the real header)."""
    flags = ['-std=c++20', '-fsyntax-only']
    for d in includes + [args.source]:
        flags += ['-I', str(d)]
    for d in filter(None, args.include.split(';')):
        flags += ['-isystem', d]

    def one(unit):
        r = subprocess.run([args.cxx, *flags, str(args.source / unit)], capture_output=True, text=True)
        return unit, r.returncode, r.stderr

    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        return {unit: (rc, err) for unit, rc, err in pool.map(one, units)}


# One field each in a grasp (a sequence element) and in a robot message, at the end of the struct.
IDL_EDITS = [
    ('grconv_grasps.idl', 'boolean depth_valid;', '        float depth_std_m;\n'),
    ('grconv_robot.idl', 'uint32 command_id;  // the last applied', '        uint32 retries;\n'),  # GripperState_'s
]
MIRROR_EDITS = [
    ('  bool depth_valid = false;', '  float depth_std_m = 0;\n'),
    ('       error = false;\n  double position = 0, force = 0;\n  uint32_t command_id = 0;',  # GripperState's
     '  uint32_t retries = 0;\n'),
]


class MessageFields(unittest.TestCase):
    def assert_fails_with(self, results, unit, *messages):
        rc, err = results[unit]
        self.assertNotEqual(rc, 0, f'{unit} compiled with the added fields')
        errors = [line for line in err.splitlines() if 'error:' in line]
        for e in errors:  # gcc: "static assertion failed", clang: "static_assert failed"
            self.assertRegex(e, 'static.assert', f'{unit} failed for another reason:\n{err[-3000:]}')
        for m in messages:
            self.assertIn(m, err, f'{unit}: the static_assert "{m}" did not fire:\n{err[-3000:]}')

    def test_unchanged_copies_compile(self):
        for unit, (rc, err) in compile_all(prepare('unchanged')).items():
            self.assertEqual(rc, 0, f'{unit} does not compile against unchanged copies:\n{err[-3000:]}')

    def test_field_in_the_idl_only_breaks_the_value_type(self):
        results = compile_all(prepare('idl_only', IDL_EDITS), units=['drivers/dds/messages.cpp'])
        self.assert_fails_with(results, 'drivers/dds/messages.cpp',
                               'msg::Grasp and grconv_msgs_msg_dds__Grasp_ (drivers/dds/idl) differ in fields',
                               'msg::GripperState and grconv_msgs_msg_dds__GripperState_ (drivers/dds/idl) differ')

    def test_field_in_the_idl_and_the_value_type_breaks_each_conversion(self):
        results = compile_all(prepare('idl_and_value_type', IDL_EDITS, MIRROR_EDITS))
        self.assertNotIn('differ in fields', ''.join(err for _, err in results.values()))
        self.assert_fails_with(results, 'drivers/dds/messages.cpp', 'encode_grasp: convert every field',
                               'decode_grasp: convert every field', 'GripperState encode: convert every field',
                               'GripperState decode: convert every field')
        self.assert_fails_with(results, 'drivers/dds/json.cpp', 'Grasp JSON: print every field',
                               'GripperState JSON: print every field')
        self.assert_fails_with(results, 'drivers/dds/received.cpp', 'valid(Grasp): judge every field',
                               'valid(GripperState): judge every field')


if __name__ == '__main__':
    unittest.main(argv=[sys.argv[0], *rest])
