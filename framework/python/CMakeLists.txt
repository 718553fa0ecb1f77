# The Python package `fusegraph` (README.md here): the pybind11 extension fusegraph._core and the
# pure-Python modules, assembled in <build>/python/fusegraph (importable with
# PYTHONPATH=<build>/python) and installed for the interpreter found by
# cmake/FusegraphPython.cmake. Added by the top level after calibration, which it binds.
set(FUSEGRAPH_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/fusegraph)
# Where `cmake --install` puts it, relative to the prefix: Debian's python3 reads
# <prefix>/lib/python3.X/dist-packages for the prefix /usr/local.
set(FUSEGRAPH_PYTHON_INSTALL_DIR
  "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
  CACHE STRING "Install folder of the Python package, relative to CMAKE_INSTALL_PREFIX")

set(_sources src/module.cc src/errors.cc src/pipeline.cc src/run.cc src/memory_source.cc
  src/memory_sink.cc src/compare.cc src/plugins.cc)
if(TARGET calibration)
  list(APPEND _sources src/calibrate.cc)
else()
  list(APPEND _sources src/calibrate_disabled.cc)
endif()
# NO_EXTRAS: no LTO or stripping (a quick build on 2 cores; the project's flags apply).
pybind11_add_module(fusegraph_python MODULE NO_EXTRAS ${_sources})
target_link_libraries(fusegraph_python PRIVATE engine io evaluate)
if(TARGET calibration)
  target_link_libraries(fusegraph_python PRIVATE calibration)
endif()
target_compile_options(fusegraph_python PRIVATE ${FUSEGRAPH_WARNINGS})
# The extension's libfusegraph decides where plugins are found (the folder beside it: the build
# tree's or the installed one's), as for the `fusegraph` executable.
file(RELATIVE_PATH _to_lib "/prefix/${FUSEGRAPH_PYTHON_INSTALL_DIR}/fusegraph"
  "/prefix/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(fusegraph_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${FUSEGRAPH_PYTHON_PACKAGE_DIR}
  BUILD_RPATH "${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}"
  INSTALL_RPATH "$ORIGIN/${_to_lib}")

# The .py files, subpackages (fusegraph.distributed) included, copied at build time (edit one and
# rebuild to update the package).
file(GLOB_RECURSE _py_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/fusegraph
  ${CMAKE_CURRENT_SOURCE_DIR}/fusegraph/*.py)
set(_copied)
foreach(_name ${_py_files})
  add_custom_command(OUTPUT ${FUSEGRAPH_PYTHON_PACKAGE_DIR}/${_name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/fusegraph/${_name}
            ${FUSEGRAPH_PYTHON_PACKAGE_DIR}/${_name}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fusegraph/${_name} VERBATIM)
  list(APPEND _copied ${FUSEGRAPH_PYTHON_PACKAGE_DIR}/${_name})
endforeach()
add_custom_target(fusegraph_python_files ALL DEPENDS ${_copied})
# `cmake --build build --target python`: the importable package (and the plugins it runs).
get_property(_fusegraph_plugins GLOBAL PROPERTY FUSEGRAPH_PLUGIN_MODULES)
add_custom_target(python DEPENDS fusegraph_python fusegraph_python_files ${_fusegraph_plugins})

install(TARGETS fusegraph_python LIBRARY DESTINATION ${FUSEGRAPH_PYTHON_INSTALL_DIR}/fusegraph)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/fusegraph/ DESTINATION ${FUSEGRAPH_PYTHON_INSTALL_DIR}/fusegraph
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
