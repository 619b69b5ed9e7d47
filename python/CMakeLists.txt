# The Python package `pomona` (python/pomona/) with its C++ core, the extension module
# pomona._core, built with Debian's pybind11 against Debian's python3 into build/python/pomona
# (PYTHONPATH=build/python) and installed where that python3 finds packages under the prefix.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)  # Debian's, whatever else is first on PATH
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module REQUIRED)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(pomona_python pomona_module.cc)
set_target_properties(pomona_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/pomona)
target_link_libraries(pomona_python PRIVATE pomona::episode yaml-cpp spdlog::spdlog)
set(pomona_py __init__.py env.py env_checker.py spaces.py)
foreach(f ${pomona_py})
  configure_file(pomona/${f} ${CMAKE_BINARY_DIR}/python/pomona/${f} COPYONLY)
  list(APPEND pomona_py_files pomona/${f})
endforeach()
# Debian's python3 reads <prefix>/lib/python3.X/dist-packages for the prefixes /usr/local (the
# default) and /usr alike, and site.getsitepackages([prefix]) lists it for any prefix.
set(POMONA_PYTHON_DIR lib/python3.${Python3_VERSION_MINOR}/dist-packages/pomona CACHE STRING
    "install folder of the pomona package")
# The installed module finds Pomona's libraries from where it lies: <prefix>/lib.
file(RELATIVE_PATH module_to_lib /${POMONA_PYTHON_DIR} /${CMAKE_INSTALL_LIBDIR})
set_target_properties(pomona_python PROPERTIES INSTALL_RPATH "$ORIGIN/${module_to_lib}")
install(TARGETS pomona_python LIBRARY DESTINATION ${POMONA_PYTHON_DIR})
install(FILES ${pomona_py_files} DESTINATION ${POMONA_PYTHON_DIR})
set(POMONA_PYTHON ${Python3_EXECUTABLE} CACHE INTERNAL "the python3 the module is built for")
