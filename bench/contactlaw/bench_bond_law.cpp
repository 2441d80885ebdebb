// Nanoseconds per bonded-contact update on a mixed path: 4096 contacts, each with its own normal
// force (tension to well into compression), driven by small random normal and shear increments
// such that most updates are elastic, some sit close to the envelope (pow() evaluated) and some
// break or slide — the mix a DEM contact loop sees. Bonds are re-formed every 64 sweeps so the
// population does not drift to all-broken.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "bondlab/contactlaw/bond_law.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"

namespace {
using namespace bondlab::contactlaw;

struct Increment {
  double du_n;
  double du_s;
};

template <class Law>
void mixed_path(benchmark::State& bench, const Law& law) {
  const auto& p = law.parameters();
  constexpr std::size_t contacts = 4096;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> normal_force(-0.8 * p.R_tb, 6.0 * std::max(p.R_tb, 1000.0));
  std::normal_distribution<double> jitter(0.0, 1.0);
  std::vector<typename Law::State> initial(contacts);
  for (auto& s : initial) {
    const double f_n = normal_force(rng);
    s = law.bonded_state(f_n >= 0 ? f_n / p.k_c : f_n / p.k_t);
    s.u_s = 0.85 * peak_shear_strength(p, f_n) * (jitter(rng) > 0 ? 1.0 : -1.0) *
            std::min(1.0, std::fabs(jitter(rng))) / p.k_s;
  }
  // Increments sized so that a contact travels ~10 % of its elastic range per sweep.
  std::vector<Increment> path(contacts * 8);
  for (auto& inc : path) inc = {2e-8 * jitter(rng), 1.5e-6 * jitter(rng)};
  auto states = initial;
  std::size_t sweep = 0;
  double sink = 0.0;
  for (auto _ : bench) {
    const Increment* inc = path.data() + (sweep % 8) * contacts;
    for (std::size_t i = 0; i < contacts; ++i) {
      const auto f = law.update(states[i], inc[i].du_n, inc[i].du_s);
      sink += f.f_s + f.f_n;
    }
    if (++sweep % 64 == 0) states = initial;
    benchmark::DoNotOptimize(sink);
  }
  bench.SetItemsProcessed(static_cast<std::int64_t>(bench.iterations() * contacts));
  std::size_t intact = 0;
  for (const auto& s : states) intact += s.status == BondStatus::intact;
  bench.counters["ns_per_update"] =
      benchmark::Counter(static_cast<double>(bench.iterations() * contacts),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  bench.counters["intact_fraction"] = static_cast<double>(intact) / contacts;
}

void BM_UpdatePaperRod(benchmark::State& state) { mixed_path(state, BondLaw(paper_rod())); }
void BM_UpdatePaperDem1kN(benchmark::State& state) { mixed_path(state, BondLaw(paper_dem(1000.0))); }
BENCHMARK(BM_UpdatePaperRod);
BENCHMARK(BM_UpdatePaperDem1kN);

// The extended law on the same path: without effects (the cost of the runtime list itself), then
// with each built-in effect at its typical values.
void BM_ExtendedNoEffectsPaperDem1kN(benchmark::State& state) {
  mixed_path(state, ExtendedLaw(paper_dem(1000.0), {}));
}
BENCHMARK(BM_ExtendedNoEffectsPaperDem1kN);

const bool effects_registered = [] {
  for (const auto* effect : EffectRegistry::instance().all()) {
    ActiveEffect active{effect, {}};
    for (const auto& parameter : effect->parameters()) active.values.push_back(parameter.typical);
    benchmark::RegisterBenchmark(
        ("BM_Effect_" + std::string(effect->name()) + "_PaperDem1kN").c_str(),
        [active](benchmark::State& state) { mixed_path(state, ExtendedLaw(paper_dem(1000.0), {active})); });
  }
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
