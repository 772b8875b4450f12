# A command for one end effector, on /robot/end_effector/<limb>_gripper/command. The robot ignores a
# command whose `id` is not the one its EndEffectorState reports.
uint32 id
string command   # one of the CMD_ names below
string   CMD_NO_OP           = no_op
string   CMD_SET             = set
string   CMD_CONFIGURE       = configure
string   CMD_REBOOT          = reboot
string   CMD_RESET           = reset
string   CMD_CALIBRATE       = calibrate
string   CMD_CLEAR_CALIBRATION = clear_calibration
string   CMD_PREPARE_TO_GRIP = prepare_to_grip
string   CMD_GRIP            = grip
string   CMD_RELEASE         = release
string   CMD_GO              = go
string   CMD_STOP            = stop
string args      # the command's arguments as a JSON object, e.g. {"position": 100.0} for go
string sender    # free text, echoed back in the state's command_sender
uint32 sequence  # echoed back in the state's command_sequence
