#pragma once
// Where bundled data lives: $GRCONV_DATA_DIR, else the install prefix's share/grconv, else the source tree.
#include <string>

namespace grconv {

std::string data_dir();             // folder holding models/ and scenes/
std::string default_model_path();   // the bundled default model (int8 when present, else float)
std::string loopback_dds_config();  // drivers/dds/loopback.xml (or its installed copy)

}  // namespace grconv
