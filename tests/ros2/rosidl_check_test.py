#!/usr/bin/python3
"""scripts/rosidl_check.py on the project's IDL and .msg files, and on broken copies of them: each kind of
disagreement (field added, bound changed, type changed, ...) must make it fail and name the field."""
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

REPO = pathlib.Path(__file__).resolve().parents[2]
CHECKER = REPO / 'scripts' / 'rosidl_check.py'
sys.path.insert(0, str(CHECKER.parent))
import rosidl_check  # noqa: E402
IDL = ['grconv_grasps.idl', 'grconv_robot.idl', 'std_msgs_header.idl']
ALLOW = []  # std_msgs/Header.frame_id: ros2/ros2_std_msgs/tighter_bounds.txt


class RosidlCheckTest(unittest.TestCase):
    def setUp(self):
        self.tmp = pathlib.Path(tempfile.mkdtemp(prefix='rosidl_check_test_'))
        shutil.copytree(REPO / 'drivers' / 'dds' / 'idl', self.tmp / 'idl')
        shutil.copytree(REPO / 'ros2' / 'grconv_msgs' / 'msg', self.tmp / 'grconv_msgs' / 'msg')
        shutil.copytree(REPO / 'ros2' / 'ros2_std_msgs', self.tmp / 'std')

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def run_checker(self, msgs=None, extra=ALLOW, in_process=True):
        """The checker on the copies: in this process through rosidl_check.check (fast: rosidl_parser's grammar
        is built once), or as the command line (exit status and printing)."""
        msgs = msgs if msgs is not None else sorted((self.tmp / 'grconv_msgs' / 'msg').glob('*.msg'))
        idl = [str(self.tmp / 'idl' / f) for f in IDL[:2]]
        if in_process:
            allowed = {extra[i + 1] for i in range(0, len(extra), 2)}
            try:
                problems = rosidl_check.check(idl, [('grconv_msgs', str(m)) for m in msgs], [self.tmp / 'std'],
                                              allowed)
            except rosidl_check.InputError as e:
                return 2, str(e)
            out = '\n'.join(problems) + (f'\n{len(problems)} difference(s)' if problems else '')
            return (1 if problems else 0), out
        cmd = [sys.executable, str(CHECKER), '--msg-path', str(self.tmp / 'std')]
        cmd += [a for f in idl for a in ('--idl', f)]
        cmd += [a for m in msgs for a in ('--msg', f'grconv_msgs:{m}')]
        r = subprocess.run(cmd + extra, capture_output=True, text=True, timeout=120)
        return r.returncode, r.stdout + r.stderr

    def edit(self, relative, old, new):
        path = self.tmp / relative
        text = path.read_text()
        self.assertIn(old, text, f'{relative} changed: update this test')
        path.write_text(text.replace(old, new, 1))

    def assert_fails(self, *needles):
        rc, out = self.run_checker()
        self.assertEqual(rc, 1, out)
        for n in needles:
            self.assertRegex(out, n)

    def test_project_files_agree(self):
        # The real tree, through the checker's own defaults (ros2/ros2_std_msgs for the dependencies).
        cmd = [sys.executable, str(CHECKER)] + [a for f in IDL for a in ('--idl', str(REPO / 'drivers/dds/idl' / f))]
        cmd += [a for m in sorted((REPO / 'ros2/grconv_msgs/msg').glob('*.msg')) for a in ('--msg', f'grconv_msgs:{m}')]
        r = subprocess.run(cmd + ALLOW, capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn('agree', r.stdout)
        rc, out = self.run_checker(in_process=False)
        self.assertEqual(rc, 0, out)

    def test_field_added_to_msg(self):
        self.edit('grconv_msgs/msg/Grasp.msg', 'bool depth_valid', 'bool depth_valid\nfloat32 extra')
        self.assert_fails(r'Grasp_ field 11 `extra`: expected `float extra`, found none')

    def test_field_added_to_idl(self):
        self.edit('idl/grconv_grasps.idl', 'boolean depth_valid;', 'boolean depth_valid;\n float extra;')
        self.assert_fails(r'Grasp_ field 11 `extra`: expected no field')

    def test_field_inserted_in_the_middle(self):
        self.edit('grconv_msgs/msg/GraspArray.msg', 'uint32 image_width', 'uint32 padding\nuint32 image_width')
        self.assert_fails(r'GraspArray_ field 4 `padding`: expected `uint32 padding`, found `uint32 image_width`')

    def test_sequence_bound_changed(self):
        self.edit('grconv_msgs/msg/GraspArray.msg', 'Grasp[<=64] grasps', 'Grasp[<=63] grasps')
        self.assert_fails(r'expected `sequence<grconv_msgs::msg::dds_::Grasp_, 63> grasps`, '
                          r'found `sequence<grconv_msgs::msg::dds_::Grasp_, 64> grasps`')

    def test_sequence_unbounded_in_msg(self):
        self.edit('grconv_msgs/msg/JointState.msg', 'float64[<=64] effort', 'float64[] effort')
        self.assert_fails(r'JointState_ field 4 `effort`: expected `sequence<double> effort`')

    def test_string_bound_changed(self):
        self.edit('idl/grconv_grasps.idl', 'const uint32 MAX_SOURCE_FRAME = 255;', 'const uint32 MAX_SOURCE_FRAME = 256;')
        self.assert_fails(r'source_frame`: expected `string<255> source_frame`, found `string<256> source_frame`',
                          r'MAX_SOURCE_FRAME: expected `const uint32 = 255`, found `const uint32 = 256`')

    def test_string_bound_inside_sequence_changed(self):
        self.edit('grconv_msgs/msg/JointCommand.msg', 'string<=64[<=32] names', 'string<=63[<=32] names')
        self.assert_fails(r'expected `sequence<string<63>, 32> names`, found `sequence<string<64>, 32> names`')

    def test_type_changed(self):
        self.edit('grconv_msgs/msg/Grasp.msg', 'float32 u ', 'float64 u ')
        self.assert_fails(r'Grasp_ field 0 `u`: expected `double u`, found `float u`')

    def test_nested_type_changed(self):
        self.edit('grconv_msgs/msg/EdgeStatus.msg', 'StageLatency max', 'Grasp max')
        self.assert_fails(r'EdgeStatus_ field 20 `max`: expected `grconv_msgs::msg::dds_::Grasp_ max`, '
                          r'found `grconv_msgs::msg::dds_::StageLatency_ max`')

    def test_array_instead_of_sequence(self):
        self.edit('grconv_msgs/msg/JointState.msg', 'float64[<=64] position', 'float64[64] position')
        self.assert_fails(r'expected `double\[64\] position`, found `sequence<double, 64> position`')

    def test_field_renamed(self):
        self.edit('idl/grconv_robot.idl', 'uint32 command_id;  // echoed', 'uint32 command_number;  // echoed')
        self.assert_fails(r'GripperCommand_ field 5 `command_id`: expected `uint32 command_id`, '
                          r'found `uint32 command_number`')

    def test_struct_without_msg(self):
        msgs = [m for m in sorted((self.tmp / 'grconv_msgs' / 'msg').glob('*.msg')) if m.name != 'GripperState.msg']
        rc, out = self.run_checker(msgs)
        self.assertEqual(rc, 1, out)
        self.assertIn('grconv_msgs::msg::dds_::GripperState_', out)
        self.assertIn('without a .msg', out)

    def test_msg_without_struct(self):
        (self.tmp / 'grconv_msgs' / 'msg' / 'Extra.msg').write_text('int32 a\n')
        self.assert_fails(r'grconv_msgs::msg::dds_::Extra_: no such struct')

    def test_keyed_member(self):
        self.edit('idl/grconv_grasps.idl', 'string<grconv_msgs::msg::GraspArray_Constants::MAX_CAMERA_ID> camera_id;',
                  '@key string<grconv_msgs::msg::GraspArray_Constants::MAX_CAMERA_ID> camera_id;')
        self.assert_fails(r'GraspArray_ field 2 `camera_id`: expected no @key')

    def test_constant_changed_added_and_missing(self):
        self.edit('grconv_msgs/msg/JointCommand.msg', 'int32 TORQUE_MODE=3', 'int32 TORQUE_MODE=5\nint32 OTHER=1')
        self.edit('grconv_msgs/msg/GripperCommand.msg', 'int32 CALIBRATE=3', '')
        self.assert_fails(r'JointCommand_Constants::TORQUE_MODE: expected `const int32 = 5`, found `const int32 = 3`',
                          r'JointCommand_Constants::OTHER: expected `const int32 OTHER = 1`, found none',
                          r'GripperCommand_Constants::CALIBRATE: expected none')

    def test_dependency_checked_against_ros2_definition(self):
        # The shipped ROS 2 Header: the IDL's bounded frame_id is a difference unless accepted explicitly (by
        # tighter_bounds.txt or the option), and a changed dependency field is caught like one of ours.
        (self.tmp / 'std' / 'tighter_bounds.txt').unlink()
        rc, out = self.run_checker(in_process=False)
        self.assertEqual(rc, 1, out)
        self.assertIn('--allow-tighter-bound std_msgs/Header.frame_id', out)
        self.assertIn('std_msgs::msg::dds_::Header_ field 1 `frame_id`: expected `string frame_id`, '
                      'found `string<128> frame_id`', out)
        rc, out = self.run_checker(extra=['--allow-tighter-bound', 'std_msgs/Header.frame_id'], in_process=False)
        self.assertEqual(rc, 0, out)
        self.edit('std/builtin_interfaces/msg/Time.msg', 'uint32 nanosec', 'int32 nanosec')
        self.assert_fails(r'builtin_interfaces::msg::dds_::Time_ field 1 `nanosec`: expected `int32 nanosec`')

    def test_tighter_bound_never_excuses_a_different_bound(self):
        self.edit('std/std_msgs/msg/Header.msg', 'string frame_id', 'string<=127 frame_id')
        self.assert_fails(r'expected `string<127> frame_id`, found `string<128> frame_id`')

    def test_dependency_missing(self):
        shutil.rmtree(self.tmp / 'std' / 'builtin_interfaces')
        self.assert_fails(r'builtin_interfaces/Time: used by a message but neither given')

    def test_every_difference_is_printed(self):
        self.edit('grconv_msgs/msg/Grasp.msg', 'float32 u ', 'float64 u ')
        self.edit('grconv_msgs/msg/StageLatency.msg', 'float32 total_ms', 'float32 total_ms\nfloat32 more_ms')
        rc, out = self.run_checker(in_process=False)
        self.assertEqual(rc, 1, out)
        self.assertIn('`u`', out)
        self.assertIn('`more_ms`', out)
        self.assertRegex(out, r'2 difference\(s\)')

    def test_unusable_input(self):
        rc, out = self.run_checker([self.tmp / 'missing.msg'], in_process=False)
        self.assertEqual(rc, 2, out)
        (self.tmp / 'idl' / 'grconv_robot.idl').write_text('module a { struct }')
        rc, out = self.run_checker(in_process=False)
        self.assertEqual(rc, 2, out)
        self.assertIn('not valid IDL', out)


if __name__ == '__main__':
    unittest.main()
