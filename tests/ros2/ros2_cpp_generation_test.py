#!/usr/bin/python3
"""ROS 2's own C++ message generator on ros2/grconv_msgs, and a C++ program built against its headers.

`rosidl_generate_interfaces` in a colcon build runs rosidl_adapter (.msg -> .idl) and then the generators. Debian 12
has both (python3-rosidl, rosidl-generator-c-cpp, librosidl-runtime-c-cpp-dev) but not rclcpp, so this runs the
same two steps by hand: the .msg files of grconv_msgs (and the std_msgs/Header and builtin_interfaces/Time they
use, from ros2/ros2_std_msgs) through the adapter and rosidl_generator_cpp, then compiles and runs a program that
fills a GraspArray as a subscriber receives it, checks the bounds the .msg files declare (BoundedVector refuses a
65th grasp) and prints the message with the generated to_yaml. A .msg that the generator rejects, or headers that
do not compile, fail the test.
Usage: ros2_cpp_generation_test.py [SOURCE_DIR]
"""
import json
import pathlib
import subprocess
import sys
import tempfile

from rosidl_adapter.msg import convert_msg_to_idl
from rosidl_generator_cpp import generate_cpp

source = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parents[2])
packages = {  # package -> folder holding msg/*.msg, in dependency order
    'builtin_interfaces': source / 'ros2/ros2_std_msgs/builtin_interfaces',
    'std_msgs': source / 'ros2/ros2_std_msgs/std_msgs',
    'grconv_msgs': source / 'ros2/grconv_msgs',
}
templates = pathlib.Path('/usr/share/rosidl_generator_cpp/resource')

PROGRAM = r'''
#include <cstdio>
#include <stdexcept>
#include "grconv_msgs/msg/grasp_array.hpp"
#include "grconv_msgs/msg/edge_status.hpp"
#include "grconv_msgs/msg/joint_command.hpp"
#include "grconv_msgs/msg/joint_state.hpp"
#include "grconv_msgs/msg/gripper_command.hpp"
#include "grconv_msgs/msg/gripper_state.hpp"

int main() {
  grconv_msgs::msg::GraspArray a;
  a.header.frame_id = "camera_color_optical_frame";
  a.header.stamp.sec = 1;
  a.camera_id = "cam0";
  grconv_msgs::msg::Grasp g;
  g.u = 320.5f;
  g.quality = 0.9f;
  a.grasps.push_back(g);
  std::printf("%s\n", grconv_msgs::msg::to_yaml(a).c_str());
  bool refused = false;
  try {
    for (int i = 0; i < 64; ++i) a.grasps.push_back(g);  // the 65th
  } catch (const std::length_error&) {
    refused = true;
  }
  if (!refused || a.grasps.size() != 64) {
    std::printf("FAIL: Grasp[<=64] did not bound the sequence (%zu)\n", a.grasps.size());
    return 1;
  }
  grconv_msgs::msg::EdgeStatus s;
  grconv_msgs::msg::JointCommand c;
  grconv_msgs::msg::JointState j;
  grconv_msgs::msg::GripperCommand gc;
  grconv_msgs::msg::GripperState gs;
  (void)s, (void)c, (void)j, (void)gc, (void)gs;
  std::printf("ok: %zu grasps, bound enforced\n", a.grasps.size());
  return 0;
}
'''


def main():
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        include = tmp / 'include'
        idl_dirs = {}
        for package, folder in packages.items():
            msgs = sorted((folder / 'msg').glob('*.msg'))
            if not msgs:
                print(f'FAIL: no .msg files in {folder}/msg')
                return 1
            idl_root = tmp / 'idl' / package
            for msg in msgs:
                convert_msg_to_idl(folder, package, msg.relative_to(folder), idl_root / 'msg')
            idl_dirs[package] = idl_root
            args = {
                'package_name': package,
                'output_dir': str(include / package),
                'template_dir': str(templates),
                'idl_tuples': [f'{idl_root}:msg/{m.stem}.idl' for m in msgs],
                'ros_interface_dependencies': [
                    f'{dep}:{p}' for dep, root in idl_dirs.items() if dep != package
                    for p in sorted((root / 'msg').glob('*.idl'))],
                'target_dependencies': [],
            }
            args_file = tmp / f'{package}_args.json'
            args_file.write_text(json.dumps(args))
            generate_cpp(str(args_file))
            print(f'generated {package}: {len(msgs)} messages')
        program = tmp / 'subscriber_side.cpp'
        program.write_text(PROGRAM)
        binary = tmp / 'subscriber_side'
        build = subprocess.run(['g++', '-std=c++17', '-Wall', '-Werror', f'-I{include}',
                                '-I/usr/include/rosidl_runtime_cpp', '-I/usr/include/rosidl_runtime_c',
                                '-I/usr/include/rosidl_typesupport_interface',
                                str(program), '-o', str(binary)], capture_output=True, text=True)
        if build.returncode != 0:
            print('FAIL: the generated headers do not compile:\n' + build.stderr[-4000:])
            return 1
        run = subprocess.run([str(binary)], capture_output=True, text=True)
        print(run.stdout)
        if run.returncode != 0 or 'frame_id: "camera_color_optical_frame"' not in run.stdout:
            print('FAIL: the program built on the generated headers did not run as expected')
            return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
