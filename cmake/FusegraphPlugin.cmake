# fusegraph_add_plugin(<name> SOURCES <src>... [LIBRARIES <lib>...])
#
# Builds the plugin module `fusegraph_<name>` (a MODULE library with hidden visibility, holding
# the manifest) into lib/fusegraph/plugins, plus `<name>_objects`, an OBJECT library with the same
# sources for executables that link the plugin statically (tests, embedded builds). Used in tree
# and, from the installed package, by third-party plugins.
#
# Every plugin links the engine (fusegraph::framework) and the header-only math
# (fusegraph::math); add fusegraph::io, fusegraph::math_autodiff, ... under LIBRARIES. The plugin's
# own folder is a public include directory of <name>_objects, so a test or benchmark that links the
# objects includes the plugin's headers by name ("gravity_monitor.hpp").
function(fusegraph_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  # In the fusegraph tree the targets are local; from the installed package they are imported.
  set(_fw fusegraph::framework)
  set(_entry fusegraph::plugin_entry)
  add_library(${name}_objects OBJECT ${ARG_SOURCES})
  target_link_libraries(${name}_objects PUBLIC ${_fw} fusegraph::math ${ARG_LIBRARIES})
  target_include_directories(${name}_objects PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
  set_target_properties(${name}_objects PROPERTIES CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON)
  if(DEFINED FUSEGRAPH_WARNINGS)
    target_compile_options(${name}_objects PRIVATE ${FUSEGRAPH_WARNINGS})
  endif()
  add_library(fusegraph_${name} MODULE $<TARGET_OBJECTS:${name}_objects>)
  target_link_libraries(fusegraph_${name} PRIVATE ${_fw} fusegraph::math ${_entry} ${ARG_LIBRARIES})
  set_target_properties(fusegraph_${name} PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden)
  if(FUSEGRAPH_IN_TREE)
    # Installed in <libdir>/fusegraph/plugins: libfusegraph and libfusegraph_io are two levels up.
    set_target_properties(fusegraph_${name} PROPERTIES
      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${FUSEGRAPH_PLUGIN_SUBDIR}
      INSTALL_RPATH "$ORIGIN/../..")
    install(TARGETS fusegraph_${name} LIBRARY DESTINATION ${FUSEGRAPH_PLUGIN_SUBDIR})
    # Every in-tree plugin module, for tests that run the CLI on the build tree.
    set_property(GLOBAL APPEND PROPERTY FUSEGRAPH_PLUGIN_MODULES fusegraph_${name})
  endif()
endfunction()
