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
configure_file(pomona/__init__.py ${CMAKE_BINARY_DIR}/python/pomona/__init__.py COPYONLY)
# Debian's python3 reads <prefix>/lib/python3/dist-packages.
set(POMONA_PYTHON_DIR lib/python3/dist-packages/pomona CACHE STRING "install folder of the pomona package")
install(TARGETS pomona_python LIBRARY DESTINATION ${POMONA_PYTHON_DIR})
install(FILES pomona/__init__.py DESTINATION ${POMONA_PYTHON_DIR})
set(POMONA_PYTHON ${Python3_EXECUTABLE} CACHE INTERNAL "the python3 the module is built for")
