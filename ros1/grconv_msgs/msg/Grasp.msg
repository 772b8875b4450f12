# One grasp rectangle: where in the image, and where in the camera frame.
float32 u         # pixel column in the full camera image
float32 v         # pixel row in the full camera image
float32 angle     # rad, (-pi/2, pi/2], anticlockwise from +u as seen on screen (v points down)
float32 width_px  # gripper opening in pixels (the grasp rectangle's long side)
float32 jaw_px    # the rectangle's short side
float32 quality   # smoothed Q map at (v, u), in [0, 1] for a trained network
float32 x         # camera optical frame (x right, y down, z forward), metres
float32 y
float32 z         # depth at the grasp centre (surface point)
float32 width_m   # gripper opening in metres at depth z
bool depth_valid  # false: no valid depth near (u, v); x, y, z, width_m are NaN
