add_subdirectory(math)

configure_file(include/fusegraph/version.hpp.in
  ${PROJECT_BINARY_DIR}/generated/fusegraph/version.hpp @ONLY)

# libfusegraph: node API, ports, params, registry, plugin loader, graph, scheduler, CSV I/O.
add_library(framework SHARED
  src/config_tree.cc
  src/yaml_tree.cc
  src/params.cc
  src/params_matrix.cc
  src/params_nested.cc
  src/port.cc
  src/ports.cc
  src/registry.cc
  src/plugin_search.cc
  src/graph.cc
  src/graph_builder.cc
  src/csv_reader.cc
  src/csv_blocks.cc
  src/csv_input.cc
  src/csv_writer.cc
  src/imu_calibration.cc src/imu_noise.cc
)
add_library(fusegraph::framework ALIAS framework)
set_target_properties(framework PROPERTIES OUTPUT_NAME fusegraph VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR} EXPORT_NAME framework)
target_include_directories(framework PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(framework PUBLIC Eigen3::Eigen PRIVATE yaml-cpp ZLIB::ZLIB Threads::Threads
  ${CMAKE_DL_LIBS})
# ISA-L (Debian libisal-dev) inflates gzip input ~3x faster than zlib; zlib is the fallback.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(ISAL QUIET IMPORTED_TARGET libisal)
endif()
if(ISAL_FOUND)
  target_link_libraries(framework PRIVATE PkgConfig::ISAL)
  target_compile_definitions(framework PRIVATE FUSEGRAPH_HAVE_ISAL=1)
else()
  message(STATUS "fusegraph: libisal not found; gzip input is inflated by zlib (slower)")
  target_compile_definitions(framework PRIVATE FUSEGRAPH_HAVE_ISAL=0)
endif()
target_compile_options(framework PRIVATE ${FUSEGRAPH_WARNINGS})
target_compile_definitions(framework PRIVATE
  FUSEGRAPH_PLUGIN_SUBDIR="${FUSEGRAPH_PLUGIN_SUBDIR}"
  FUSEGRAPH_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${FUSEGRAPH_PLUGIN_SUBDIR}")

# Linked into each plugin module: the per-library registry and the exported manifest.
add_library(plugin_entry STATIC src/plugin_entry.cc)
add_library(fusegraph::plugin_entry ALIAS plugin_entry)
target_link_libraries(plugin_entry PUBLIC framework)
set_target_properties(plugin_entry PROPERTIES CXX_VISIBILITY_PRESET hidden
  POSITION_INDEPENDENT_CODE ON OUTPUT_NAME fusegraph_plugin_entry)
target_compile_options(plugin_entry PRIVATE ${FUSEGRAPH_WARNINGS})

install(TARGETS framework plugin_entry EXPORT fusegraphTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/fusegraph DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_BINARY_DIR}/generated/fusegraph/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fusegraph)
