#pragma once
// Sample preparation as in the paper (Section 3.2):
//  (1) multi-layer under-compaction (Jiang, Konrad & Leroueil 2003) to the planar void ratio e;
//  (2) 1D compression at `pressure` with fixed lateral walls until equilibrium;
//  (bonding, step 3, is done by each test with its R_tb; see biaxial.hpp).
//
// Under-compaction, layered variant (docs/dem.md): the discs are split into `layers` layers,
// bottom first. Each layer is placed by random sequential addition above the material already
// there, at a loose packing, and compacted by the top wall moving down at a constant speed until
// the assembly of layers 1..k has the void ratio e_k = e·(1 + U_k), U_k = U·(L−k)/(L−1): lower
// layers are left looser because compacting the layers above densifies them further. The last
// layer brings the whole assembly to exactly e (the top wall's position is set by e). Frictional
// contacts (μ of the config), no gravity, local damping.

#include <functional>
#include <string>

#include "bondlab/dem/sample_file.hpp"

namespace bondlab::dem {

using LogFunction = std::function<void(const std::string&)>;

[[nodiscard]] Sample prepare_sample(const Config& config, const LogFunction& log = {});

}  // namespace bondlab::dem
