# bondlab_add_library(NAME src...) — one bondlab library: target bondlab_NAME with alias
# bondlab::NAME, public headers in include/ (installed), exported in bondlabTargets, our warnings.
function(bondlab_add_library name)
  set(target bondlab_${name})
  add_library(${target} ${ARGN})
  add_library(bondlab::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_link_libraries(${target} PRIVATE bondlab_warnings)
  # The Python module (python/) is a shared object that links these static libraries.
  if(BONDLAB_PYTHON)
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
  install(TARGETS ${target} EXPORT bondlabTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
