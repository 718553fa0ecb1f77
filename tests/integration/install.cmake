# Out-of-tree plugin against the installed package (examples/custom_plugin).
add_test(NAME install_and_custom_plugin
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_and_custom_plugin.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR})
set_tests_properties(install_and_custom_plugin PROPERTIES TIMEOUT 600 LABELS integration)
