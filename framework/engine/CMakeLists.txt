# libfusegraph (fusegraph::framework): node API, typed ports, strict params, config tree and YAML,
# node registry and plugin loader, graph builder and scheduler. Public headers: fusegraph/*.hpp,
# which need Eigen and the standard library only (yaml-cpp and dl stay private).
#
# Only what the headers mark FUSEGRAPH_API is exported (hidden visibility preset; export macro
# from GenerateExportHeader in the generated fusegraph/export.hpp).
include(GenerateExportHeader)

configure_file(include/fusegraph/version.hpp.in
  ${PROJECT_BINARY_DIR}/generated/fusegraph/version.hpp @ONLY)

add_library(engine SHARED
  src/config_tree.cc
  src/yaml_tree.cc
  src/params.cc
  src/params_matrix.cc
  src/params_nested.cc
  src/params_choice.cc
  src/port.cc
  src/ports.cc
  src/registry.cc
  src/plugin_search.cc
  src/graph.cc
  src/graph_builder.cc
  src/config_overrides.cc
  src/input_node.cc
  src/pipeline.cc
)
add_library(fusegraph::engine ALIAS engine)
add_library(fusegraph::framework ALIAS engine)
set_target_properties(engine PROPERTIES OUTPUT_NAME fusegraph EXPORT_NAME framework
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
generate_export_header(engine BASE_NAME fusegraph EXPORT_MACRO_NAME FUSEGRAPH_API
  EXPORT_FILE_NAME ${PROJECT_BINARY_DIR}/generated/fusegraph/export.hpp)
target_include_directories(engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(engine PUBLIC Eigen3::Eigen PRIVATE yaml-cpp ${CMAKE_DL_LIBS})
target_compile_features(engine PUBLIC cxx_std_20)
target_compile_options(engine PRIVATE ${FUSEGRAPH_WARNINGS})
target_compile_definitions(engine PRIVATE
  FUSEGRAPH_PLUGIN_SUBDIR="${FUSEGRAPH_PLUGIN_SUBDIR}"
  FUSEGRAPH_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${FUSEGRAPH_PLUGIN_SUBDIR}")

# Linked into each plugin module (and into executables that link plugins statically): the
# per-library node list and the exported manifest. Hidden, so each module has its own list.
add_library(plugin_entry STATIC src/plugin_entry.cc)
add_library(fusegraph::plugin_entry ALIAS plugin_entry)
target_link_libraries(plugin_entry PUBLIC engine)
set_target_properties(plugin_entry PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON OUTPUT_NAME fusegraph_plugin_entry)
target_compile_options(plugin_entry PRIVATE ${FUSEGRAPH_WARNINGS})

install(TARGETS engine plugin_entry EXPORT fusegraphTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/fusegraph DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_BINARY_DIR}/generated/fusegraph/version.hpp
  ${PROJECT_BINARY_DIR}/generated/fusegraph/export.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fusegraph)
