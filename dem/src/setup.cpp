#include "bondlab/dem/setup.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

#include "bondlab/contactlaw/paper_values.hpp"

namespace bondlab::dem {

EngineSettings engine_settings(const Config& c) {
  EngineSettings s;
  s.time_step = c.time_step;
  s.time_step_safety = c.time_step_safety;
  s.skin = c.skin;
  s.local_damping = c.local_damping;
  s.contact_damping = c.contact_damping;
  s.wall_k_n = c.wall_k_n;
  s.thickness = c.thickness;
  return s;
}

contactlaw::BondParameters dem_parameters(const Config& c, double R_tb) {
  auto p = contactlaw::paper_dem(R_tb);
  p.k_t = c.k_n;
  p.k_c = c.k_n;
  p.k_s = c.k_s;
  p.mu = c.mu;
  return p;
}

contactlaw::BondParameters with_envelope_shape(contactlaw::BondParameters dem,
                                               const contactlaw::BondParameters& rod) {
  dem.R_s0 = rod.R_s0 / rod.R_tb * dem.R_tb;
  dem.m = rod.m;
  dem.n = rod.n;
  contactlaw::validate(dem);
  return dem;
}

contactlaw::BondParameters frictional_parameters(const Config& c) { return dem_parameters(c, 0.0); }

void apply_threads(const Config& c) {
#ifdef _OPENMP
  if (c.threads > 0) omp_set_num_threads(c.threads);
#else
  (void)c;
#endif
}

}  // namespace bondlab::dem
