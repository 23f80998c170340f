# The Python package `uavarena`, assembled in build/python/uavarena: the compiled _uavarena
# module (module.cpp) beside the package's Python files (uavarena/*.py), so that
# PYTHONPATH=build/python imports it from the build tree.
set(PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/uavarena)
pybind11_add_module(_uavarena MODULE module.cpp)
target_link_libraries(_uavarena PRIVATE uavarena_cli)
set_target_properties(_uavarena PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PACKAGE_DIR})

file(GLOB PACKAGE_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/uavarena/*.py)
set(COPIED_FILES)
foreach(f ${PACKAGE_FILES})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${PACKAGE_DIR}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${PACKAGE_DIR}/${name}
                     DEPENDS ${f})
  list(APPEND COPIED_FILES ${PACKAGE_DIR}/${name})
endforeach()
add_custom_target(uavarena_python ALL DEPENDS ${COPIED_FILES} _uavarena)

# pytest runs from the source tree (the tests read models/ and compare with the binary).
add_test(NAME python_tests
         COMMAND ${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(python_tests PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;UAVARENA_BIN=$<TARGET_FILE:uavarena>"
  TIMEOUT 600)
