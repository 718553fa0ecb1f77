# The Python package's pytest files (framework/python), one ctest test per file, label `python`
# (not `unit`: they need the built package, plugins and CLI). Run by the interpreter the package
# was built for, with the build tree's package first on PYTHONPATH; tests that need
# ../shared/data skip when it is absent. Each file has its own temporary folder (--basetemp, in the
# build tree), so that ctest -j runs them side by side.
file(GLOB _fusegraph_pytests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(_file ${_fusegraph_pytests})
  get_filename_component(_stem ${_file} NAME_WE)
  add_test(NAME python_${_stem}
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
            --basetemp=${CMAKE_CURRENT_BINARY_DIR}/tmp_${_stem} ${_file}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python_${_stem} PROPERTIES TIMEOUT 600 LABELS python
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;FUSEGRAPH_CLI=$<TARGET_FILE:fusegraph>;FUSEGRAPH_SOURCE_DIR=${PROJECT_SOURCE_DIR};FUSEGRAPH_SHARED_DATA_DIR=${PROJECT_SOURCE_DIR}/../shared/data;PYTHONDONTWRITEBYTECODE=1")
endforeach()
