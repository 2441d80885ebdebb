# Effects of your own: every user_effects/*.cpp is compiled into the bondlab program (an OBJECT library,
# so the one-line static registration in each file is never dropped by the linker). One file per
# effect; see docs/effects.md.
file(GLOB bondlab_user_effect_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(bondlab_user_effect_sources)
  add_library(bondlab_user_effects OBJECT ${bondlab_user_effect_sources})
  target_link_libraries(bondlab_user_effects PUBLIC bondlab::contactlaw PRIVATE bondlab_warnings)
  if(BONDLAB_PYTHON)
    set_target_properties(bondlab_user_effects PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
else()
  add_library(bondlab_user_effects INTERFACE)
endif()
