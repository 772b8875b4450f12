#!/usr/bin/python3
"""ros1/grconv_msgs against ros2/grconv_msgs: every message in both, the same fields in the same order with the
same types (ROS 2's bounded strings and sequences are plain ones in ROS 1), the same constants, parsed by each
generation's own parser (Debian's genmsg and rosidl_adapter); the catkin package lists every .msg; and genmsg
computes an md5 for each with Debian's std_msgs/Header, as gencpp and genpy do.

  ros1_msgs_check.py REPO
"""
import pathlib
import re
import sys
import tempfile
import unittest

import genmsg
import genmsg.msg_loader as loader
import std_msgs.msg
from rosidl_adapter.parser import parse_message_string

REPO = pathlib.Path(sys.argv.pop(1) if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parents[2])
ROS1 = REPO / 'ros1' / 'grconv_msgs'
ROS2 = REPO / 'ros2' / 'grconv_msgs'


def ros2_fields(path):
    spec = parse_message_string('grconv_msgs', path.stem, path.read_text())
    fields = []
    for f in spec.fields:
        t = f.type
        base = t.type if t.pkg_name is None else f'{t.pkg_name}/{t.type}'
        if base == 'Header' or base == 'std_msgs/Header':
            base = 'std_msgs/Header'
        elif t.pkg_name == 'grconv_msgs':
            base = t.type
        fields.append((f.name, base + ('[]' if t.is_array and not t.array_size else
                                        f'[{t.array_size}]' if t.is_array and not t.is_upper_bound else
                                        '[]' if t.is_array else '')))
    constants = [(c.name, c.type, c.value) for c in spec.constants]
    return fields, constants


def ros1_spec(path, context, search):
    return loader.load_msg_by_type(context, f'grconv_msgs/{path.stem}', search)


class Ros1Msgs(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        header = pathlib.Path(cls.tmp.name) / 'std_msgs'
        header.mkdir()
        (header / 'Header.msg').write_text(std_msgs.msg.Header._full_text)
        cls.search = {'grconv_msgs': [str(ROS1 / 'msg')], 'std_msgs': [str(header)]}

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_same_messages_and_all_listed_in_the_catkin_package(self):
        ros1 = sorted(p.name for p in (ROS1 / 'msg').glob('*.msg'))
        self.assertEqual(ros1, sorted(p.name for p in (ROS2 / 'msg').glob('*.msg')))
        listed = re.findall(r'^\s+(\w+\.msg)\s*$', (ROS1 / 'CMakeLists.txt').read_text(), re.M)
        self.assertEqual(sorted(listed), ros1)
        self.assertIn('<name>grconv_msgs</name>', (ROS1 / 'package.xml').read_text())

    def test_same_fields_and_constants(self):
        for path in sorted((ROS1 / 'msg').glob('*.msg')):
            with self.subTest(msg=path.stem):
                spec = ros1_spec(path, loader.MsgContext.create_default(), self.search)
                fields2, constants2 = ros2_fields(ROS2 / 'msg' / path.name)
                self.assertEqual([n for n, _ in fields2], spec.names)
                for (name, t2), t1 in zip(fields2, spec.types):
                    t1 = 'std_msgs/Header' if t1 == 'Header' else t1
                    t1 = t1.replace('grconv_msgs/', '')
                    self.assertEqual(t1, t2, f'{path.stem}.{name}')
                self.assertEqual([(c.name, c.type, c.val) for c in spec.constants], constants2)

    def test_genmsg_computes_each_md5(self):
        context = loader.MsgContext.create_default()
        for path in sorted((ROS1 / 'msg').glob('*.msg')):
            spec = ros1_spec(path, context, self.search)
            loader.load_depends(context, spec, self.search)
            md5 = genmsg.compute_md5(context, spec)
            self.assertRegex(md5, r'^[0-9a-f]{32}$')


if __name__ == '__main__':
    unittest.main()
