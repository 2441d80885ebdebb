# bondlab::specimen — the loop at the specimen level: the DEM's parameters fitted to measured
# triaxial curves (a population search, one generation = one campaign, a noise model from the
# replicate samples) and measured-like curves from a hidden specimen. Its own library because it
# stands on the campaign library (the DEM) and on pagmo2, which the rod-level calibration needs
# neither of; a specimen-level diagnosis reuses its forward model (forward_model.hpp).
find_package(pagmo REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
bondlab_add_library(specimen
  src/free_parameter.cpp
  src/misfit.cpp
  src/forward_model.cpp
  src/fit.cpp
  src/uncertainty.cpp
  src/calibration.cpp
  src/curve_figures.cpp
  src/fit_html.cpp
  src/diagnosis_html.cpp
  src/synthetic.cpp
  src/features.cpp
  src/diagnosis.cpp
  src/diagnosis_report.cpp)
target_link_libraries(bondlab_specimen PUBLIC bondlab::campaign
                      PRIVATE Pagmo::pagmo Eigen3::Eigen toml11::toml11 nlohmann_json::nlohmann_json
                              fmt::fmt)
