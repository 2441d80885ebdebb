# Benchmarks print their figures; they are programs, not tests. Each bench/<lib>/ adds its own.
find_package(benchmark REQUIRED)
foreach(dir contactlaw calibration diagnosis dem)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
