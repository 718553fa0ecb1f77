# The Python package (framework/python): FUSEGRAPH_BUILD_PYTHON is ON by default when pybind11
# and a Python interpreter with its development headers are found. The interpreter is the one
# compare's --plots uses: $FUSEGRAPH_PYTHON, else Debian's /usr/bin/python3 (where python3-numpy
# and python3-pandas live; a pyenv or venv python3 earlier on PATH may lack them), else python3.
set(_fusegraph_python_found OFF)
set(_fusegraph_python_why "")
if(NOT DEFINED CACHE{FUSEGRAPH_BUILD_PYTHON} OR FUSEGRAPH_BUILD_PYTHON)
  if(NOT Python_EXECUTABLE)
    if(DEFINED ENV{FUSEGRAPH_PYTHON})
      set(Python_EXECUTABLE "$ENV{FUSEGRAPH_PYTHON}")
    elseif(EXISTS /usr/bin/python3)
      set(Python_EXECUTABLE /usr/bin/python3)
    endif()
  endif()
  find_package(Python 3.8 QUIET COMPONENTS Interpreter Development.Module)
  if(NOT Python_FOUND)
    set(_fusegraph_python_why "no Python 3 interpreter with its headers (python3-dev)")
  else()
    set(PYBIND11_FINDPYTHON ON)  # pybind11 uses the Python found above
    find_package(pybind11 2.6 CONFIG QUIET)
    if(pybind11_FOUND)
      set(_fusegraph_python_found ON)
    else()
      set(_fusegraph_python_why "pybind11 not found (pybind11-dev)")
    endif()
  endif()
endif()
option(FUSEGRAPH_BUILD_PYTHON
  "Build the Python package fusegraph (pybind11) into build/python and its pytest tests"
  ${_fusegraph_python_found})
if(FUSEGRAPH_BUILD_PYTHON AND NOT _fusegraph_python_found)
  message(FATAL_ERROR "FUSEGRAPH_BUILD_PYTHON is ON but ${_fusegraph_python_why}: run "
                      "scripts/setup, or configure with -DFUSEGRAPH_BUILD_PYTHON=OFF")
endif()
if(FUSEGRAPH_BUILD_PYTHON)
  message(STATUS "fusegraph: Python package for ${Python_EXECUTABLE} (${Python_VERSION}), "
                 "pybind11 ${pybind11_VERSION}")
elseif(_fusegraph_python_why)
  message(STATUS "fusegraph: not building the Python package: ${_fusegraph_python_why}")
else()
  message(STATUS "fusegraph: not building the Python package (FUSEGRAPH_BUILD_PYTHON=OFF)")
endif()
