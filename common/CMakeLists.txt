bondlab_add_library(common
  src/units.cpp
  src/atomic_file.cpp
  src/file_link.cpp
  src/input_error.cpp
  src/output_set.cpp
  src/foreign_exception.cpp
  src/utf8.cpp
  src/gnuplot.cpp
  src/csv_table.cpp
  src/distributions.cpp
  src/interrupt.cpp
  src/command_line.cpp
  src/output_lock.cpp
  src/svg_plot.cpp
  src/html_report.cpp)
# fast-cpp-csv-parser (libfccp-dev) splits every CSV file bondlab reads (csv_table.cpp); Boost.Math
# (libboost-math-dev) computes every quantile (distributions.cpp). Both are header-only and used
# only inside this library's sources, so that neither reaches the public headers or the consumers
# of an installed bondlab. fccp's read-ahead thread is compiled out (CSV_IO_NO_THREAD): bondlab hands
# it text already in memory.
# {fmt} formats the numbers of the SVG figures (svg_plot.cpp); private, as in the other libraries
# (bondlabConfig.cmake finds it for the consumers of the static libraries).
find_path(BONDLAB_FCCP_INCLUDE_DIR libfccp/csv.h REQUIRED)
find_package(Boost 1.74 REQUIRED)
target_include_directories(bondlab_common SYSTEM PRIVATE ${BONDLAB_FCCP_INCLUDE_DIR})
target_link_libraries(bondlab_common PRIVATE $<BUILD_INTERFACE:Boost::headers> fmt::fmt)
