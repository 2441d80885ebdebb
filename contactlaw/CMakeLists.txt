bondlab_add_library(contactlaw
  src/parameters.cpp
  src/test_type.cpp
  src/bond_law.cpp
  src/envelope.cpp
  src/rod_test.cpp
  src/rod_path.cpp
  src/path_csv.cpp
  src/rod_csv.cpp
  src/law_file.cpp
  src/extended_law.cpp
  src/any_law.cpp
  src/effect_registry.cpp)
file(GLOB bondlab_builtin_effects CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/builtin_effects/*.cpp)
target_sources(bondlab_contactlaw PRIVATE ${bondlab_builtin_effects})
target_link_libraries(bondlab_contactlaw PUBLIC bondlab::common PRIVATE toml11::toml11 fmt::fmt)
