cmake_minimum_required(VERSION 3.22)
# C is enabled because CMake's FindHDF5 probes the C compiler wrapper.
project(bondlab VERSION 0.1.0 DESCRIPTION "Cemented granular contacts: bond law, calibration, 2D DEM"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BONDLAB_BUILD_TESTS "Build the GoogleTest suites" ON)
option(BONDLAB_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(BONDLAB_WERROR "Treat compiler warnings as errors" OFF)
option(BONDLAB_FUZZ "Build the libFuzzer targets of fuzz/ and every other target with ASan + UBSan (clang)" OFF)
if(BONDLAB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BONDLAB_FUZZ needs clang (CXX=clang++-14): libFuzzer is part of clang")
  endif()
  # libFuzzer's coverage, AddressSanitizer and UndefinedBehaviorSanitizer on every target, the tests
  # included: one build serves the fuzzers and the sanitized test suite (scripts/sanitize.sh).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/BondlabLibrary.cmake)

# Warnings for our own targets only (third-party headers are included as SYSTEM by their targets).
add_library(bondlab_warnings INTERFACE)
target_compile_options(bondlab_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                                  -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual>
  # GCC 12 reports false -Wrestrict positives inside libstdc++ for "literal" + std::string (GCC bug 105329).
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>
  $<$<AND:$<BOOL:${BONDLAB_WERROR}>,$<CXX_COMPILER_ID:GNU,Clang>>:-Werror>)

find_package(toml11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
# Python: the tests that open the HTML reports and, with its headers, pybind11 and numpy, the
# bondlab module (python/). Debian's interpreter where there is one, for its python3-numpy; another
# is chosen with -DPython3_EXECUTABLE=...
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter OPTIONAL_COMPONENTS Development.Module NumPy)
find_package(pybind11 2.6 CONFIG QUIET)
set(bondlab_python_default OFF)
# Not in the sanitized build: an interpreter that loads an ASan-instrumented module needs the ASan
# runtime preloaded, and the module's code is the libraries' that the sanitized suite runs anyway.
if(Python3_Development.Module_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND AND NOT BONDLAB_FUZZ)
  set(bondlab_python_default ON)
endif()
option(BONDLAB_PYTHON "Build the bondlab Python module (pybind11, python3-dev, python3-numpy)"
       ${bondlab_python_default})

add_subdirectory(common)
add_subdirectory(contactlaw)
foreach(lib calibration dem)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()
if(TARGET bondlab_calibration)
  add_subdirectory(diagnosis)  # builds on the calibration library
endif()
if(TARGET bondlab_dem)
  add_subdirectory(campaign)  # builds on the DEM library
  add_subdirectory(specimen)  # builds on the campaign library
endif()
add_subdirectory(user_effects)
add_subdirectory(apps)
if(BONDLAB_PYTHON AND TARGET bondlab_campaign AND TARGET bondlab_diagnosis)
  add_subdirectory(python)
endif()

# ---- install + export so that find_package(bondlab) works from other projects
install(EXPORT bondlabTargets NAMESPACE bondlab:: FILE bondlabTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bondlab)
configure_package_config_file(cmake/bondlabConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/bondlabConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bondlab)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/bondlabConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/bondlabConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/bondlabConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bondlab)
install(TARGETS bondlab_warnings EXPORT bondlabTargets)

if(BONDLAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BONDLAB_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(BONDLAB_FUZZ)
  add_subdirectory(fuzz)
endif()
