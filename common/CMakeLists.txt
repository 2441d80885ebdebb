bondlab_add_library(common
  src/units.cpp
  src/atomic_file.cpp
  src/input_error.cpp
  src/output_set.cpp
  src/foreign_exception.cpp
  src/utf8.cpp
  src/gnuplot.cpp)
