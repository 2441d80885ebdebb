find_package(GTest REQUIRED)
include(GoogleTest)

# bondlab_add_test(NAME SOURCES... LIBRARIES...) — one GoogleTest executable, each TEST a CTest case.
function(bondlab_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES} GTest::gtest_main GTest::gmock bondlab_warnings)
  target_compile_definitions(${name} PRIVATE
    BONDLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BONDLAB_BINARY_DIR="${PROJECT_BINARY_DIR}"
    BONDLAB_EXECUTABLE="$<TARGET_FILE:bondlab>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

foreach(dir common contactlaw calibration diagnosis dem campaign specimen cli robustness consumer html python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
