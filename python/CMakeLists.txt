# The pybind11 module mrsim._mrsim and the pure-Python package mrsim
# (python/mrsim: envs, spaces), both into build/python/mrsim: importable with
# PYTHONPATH=build/python (docs/python.md).
if(NOT Python_FOUND)
  find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
endif()
find_package(pybind11 2.10 CONFIG REQUIRED)

# The module is a shared object that links the static libraries, so they
# are compiled as position-independent code; -fno-semantic-interposition
# keeps the inlining of functions within a file as in the executables.
foreach(lib mrsim_planners mrsim_sim mrsim_render mrsim_experiments)
  set_property(TARGET ${lib} PROPERTY POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${lib} PRIVATE -fno-semantic-interposition)
endforeach()

set(MRSIM_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
pybind11_add_module(_mrsim MODULE NO_EXTRAS module.cc engagement_stepper.cc)
target_link_libraries(_mrsim PRIVATE mrsim_experiments)
mrsim_target_options(_mrsim)
set_target_properties(_mrsim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${MRSIM_PYTHON_DIR}/mrsim)
# The coverage build (make coverage) instruments the libraries; the module
# must then link the gcov runtime itself.
if(CMAKE_CXX_FLAGS MATCHES "--coverage")
  target_link_options(_mrsim PRIVATE --coverage)
endif()

# The package's Python files, copied next to the module on every build.
file(GLOB_RECURSE _mrsim_py RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mrsim/*.py)
set(_mrsim_py_out)
foreach(f ${_mrsim_py})
  add_custom_command(OUTPUT ${MRSIM_PYTHON_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${MRSIM_PYTHON_DIR}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f} VERBATIM)
  list(APPEND _mrsim_py_out ${MRSIM_PYTHON_DIR}/${f})
endforeach()
add_custom_target(mrsim_python ALL DEPENDS ${_mrsim_py_out} _mrsim)

# tests/python (pytest), one ctest entry per file.
if(MRSIM_BUILD_TESTS)
  file(GLOB _mrsim_py_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/python/test_*.py)
  foreach(t ${_mrsim_py_tests})
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME python_${name}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python_${name} PROPERTIES TIMEOUT 900
      ENVIRONMENT "PYTHONPATH=${MRSIM_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1;MRSIM_BINARY=$<TARGET_FILE:mrsim>")
  endforeach()
endif()
