bondlab_add_library(common
  src/units.cpp
  src/atomic_file.cpp
  src/input_error.cpp)
