# The layer table as data: which libraries make up each layer (a row of README.md's "Layout" table) and which
# layers each may link. grconv_check_layers() (called at the end of the top-level CMakeLists.txt) fails the
# configure step, naming both targets, when a library links one that its row does not allow, when a grconv_*
# library is in no row, or when a row allows a later row (dependencies point down the table only). The build
# writes the table to <build>/layers.txt; tests/layers checks that README.md's table says the same.

# grconv_layer(<row> FOLDER <folder> TARGETS <target>... [MAY_LINK <row>...]): the next row, up the table.
# Targets are written grconv::<name> (the aliases) or by their own name (the IDL message targets).
function(grconv_layer row)
  cmake_parse_arguments(ARG "" "FOLDER" "TARGETS;MAY_LINK" ${ARGN})
  get_property(rows GLOBAL PROPERTY GRCONV_LAYERS)
  foreach(allowed IN LISTS ARG_MAY_LINK)
    if(NOT allowed IN_LIST rows)
      message(FATAL_ERROR "layer table (cmake/GrconvLayers.cmake): row ${row} may link ${allowed}, which is not an "
                          "earlier row: dependencies point down the table only")
    endif()
  endforeach()
  set_property(GLOBAL APPEND PROPERTY GRCONV_LAYERS ${row})
  set_property(GLOBAL PROPERTY GRCONV_LAYER_${row}_FOLDER ${ARG_FOLDER})
  set_property(GLOBAL PROPERTY GRCONV_LAYER_${row}_TARGETS ${ARG_TARGETS})
  set_property(GLOBAL PROPERTY GRCONV_LAYER_${row}_MAY_LINK ${ARG_MAY_LINK})
  foreach(target IN LISTS ARG_TARGETS)
    string(REPLACE "grconv::" "grconv_" real ${target})
    set_property(GLOBAL PROPERTY GRCONV_LAYER_OF_${real} ${row})
  endforeach()
endfunction()

# Every library and executable defined under `dir`.
function(grconv_targets_under dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    grconv_targets_under(${sub} sub_targets)
    list(APPEND targets ${sub_targets})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

function(grconv_check_layers)
  grconv_targets_under(${PROJECT_SOURCE_DIR} targets)
  get_property(rows GLOBAL PROPERTY GRCONV_LAYERS)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    get_property(row GLOBAL PROPERTY GRCONV_LAYER_OF_${target})
    if(NOT row)
      get_target_property(source_dir ${target} SOURCE_DIR)
      file(RELATIVE_PATH source_dir ${PROJECT_SOURCE_DIR} ${source_dir})
      if(target MATCHES "^grconv_" AND type MATCHES "LIBRARY$" AND NOT source_dir MATCHES "^(tests|fuzz)(/|$)")
        message(FATAL_ERROR "${target} is in no row of the layer table (cmake/GrconvLayers.cmake): add it to the row "
                            "of its folder")
      endif()
      continue()  # programs, tests, benchmarks and fuzzers (and their helper libraries) link what they run
    endif()
    get_property(may_link GLOBAL PROPERTY GRCONV_LAYER_${row}_MAY_LINK)
    grconv_direct_links(${target} links)
    foreach(dep IN LISTS links)
      get_property(dep_row GLOBAL PROPERTY GRCONV_LAYER_OF_${dep})
      if(NOT dep_row OR dep_row STREQUAL row OR dep_row IN_LIST may_link)
        continue()  # outside libraries (checked by the packages' Depends), the same row, or an allowed one
      endif()
      message(FATAL_ERROR "layer table: ${target} (row ${row}) links ${dep} (row ${dep_row}), which row ${row} may "
                          "not link (it may link: ${may_link}). Move the code to its layer or change the table in "
                          "cmake/GrconvLayers.cmake and README.md together.")
    endforeach()
  endforeach()
  set(text "")
  foreach(row IN LISTS rows)
    get_property(folder GLOBAL PROPERTY GRCONV_LAYER_${row}_FOLDER)
    get_property(row_targets GLOBAL PROPERTY GRCONV_LAYER_${row}_TARGETS)
    get_property(may_link GLOBAL PROPERTY GRCONV_LAYER_${row}_MAY_LINK)
    list(JOIN row_targets " " row_targets)
    list(JOIN may_link " " may_link)
    string(APPEND text "${row}|${folder}|${row_targets}|${may_link}\n")
  endforeach()
  file(WRITE ${PROJECT_BINARY_DIR}/layers.txt "${text}")
endfunction()
