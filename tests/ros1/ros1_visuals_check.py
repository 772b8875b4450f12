#!/usr/bin/python3
"""A ROS 1 client of grconv-edge and grconv-controller --ros1-publish, with Debian's rospy and tf2_ros: typed
subscribers (rospy connects only when the publisher's md5 equals its own) for the grasps (ros1/grconv_msgs),
the overlay, the markers and the selected grasp, and a tf2_ros lookup of base -> the camera's optical frame.
Prints one JSON object with what it received, then exits 0; exits 1 when something did not arrive in time.

  ros1_visuals_check.py NAMESPACE BASE_FRAME CAMERA_FRAME TIMEOUT_S
"""
import json
import sys
import threading

import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped
from grconv_msgs.msg import GraspArray
from sensor_msgs.msg import Image
from visualization_msgs.msg import MarkerArray


def main():
    ns, base, camera, timeout = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
    prefix = '/' + ns.strip('/') + '/grconv/' if ns.strip('/') else '/grconv/'
    rospy.init_node('grconv_visuals_check', anonymous=True, disable_signals=True)
    got = {}
    done = threading.Event()
    wanted = ('grasps', 'overlay', 'markers', 'target')

    def keep(name, summary):
        if name not in got:
            got[name] = summary
            if all(w in got for w in wanted):
                done.set()

    rospy.Subscriber(prefix + 'grasps', GraspArray, lambda m: keep('grasps', {
        'frame_id': m.header.frame_id, 'grasps': len(m.grasps), 'image_width': m.image_width,
        'md5': GraspArray._md5sum}))
    rospy.Subscriber(prefix + 'overlay', Image, lambda m: keep('overlay', {
        'frame_id': m.header.frame_id, 'width': m.width, 'height': m.height, 'encoding': m.encoding,
        'step': m.step, 'bytes': len(m.data)}))
    rospy.Subscriber(prefix + 'markers', MarkerArray, lambda m: keep('markers', {
        'count': len(m.markers), 'first_action': m.markers[0].action if m.markers else None,
        'types': [k.type for k in m.markers], 'frame_id': m.markers[-1].header.frame_id if m.markers else ''}))
    rospy.Subscriber(prefix + 'target', PoseStamped, lambda m: keep('target', {
        'frame_id': m.header.frame_id,
        'position': [m.pose.position.x, m.pose.position.y, m.pose.position.z],
        'rotation_xyzw': [m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w]}))
    buffer = tf2_ros.Buffer()
    tf2_ros.TransformListener(buffer)
    ok = done.wait(timeout)
    try:
        t = buffer.lookup_transform(base, camera, rospy.Time(0), rospy.Duration(max(1.0, timeout / 4)))
        got['transform'] = {
            'parent': t.header.frame_id, 'child': t.child_frame_id,
            'translation': [t.transform.translation.x, t.transform.translation.y, t.transform.translation.z],
            'rotation_xyzw': [t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
                              t.transform.rotation.w]}
    except tf2_ros.TransformException as e:
        got['transform_error'] = str(e)
        ok = False
    print(json.dumps(got), flush=True)
    rospy.signal_shutdown('done')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
