# The `bondlab` Python module (pybind11; docs/python.md). Built into build/python (importable with
# PYTHONPATH=build/python) and installed next to Python's other modules by `cmake --install`.
find_package(pybind11 2.6 CONFIG REQUIRED)
pybind11_add_module(bondlab_python MODULE bondlab_module.cpp)
set_target_properties(bondlab_python PROPERTIES OUTPUT_NAME bondlab LIBRARY_OUTPUT_DIRECTORY
                                                ${PROJECT_BINARY_DIR}/python)
target_link_libraries(bondlab_python PRIVATE bondlab::calibration bondlab::diagnosis bondlab::dem bondlab::campaign
                      bondlab_user_effects)
set(BONDLAB_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "where `cmake --install` puts the bondlab Python module (relative to the prefix)")
install(TARGETS bondlab_python LIBRARY DESTINATION ${BONDLAB_PYTHON_INSTALL_DIR})
