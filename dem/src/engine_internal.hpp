#pragma once
// What the engine's source files share and nothing else sees: the OpenMP shims, the clock, the
// pair key of the sorted list, the software prefetch and the law dispatch (Engine::with_law).
// The engine is split by concern: engine.cpp (construction, laws, bonds, diagnostics, records),
// neighbour_list.cpp (cell grid, Verlet list, history carried over), thread_partition.cpp (disc
// ranges, cross contacts, work shares), wall_forces.cpp (the walls' totals), step.cpp (one step:
// the phases of a pass), with the kernels in contact_kernel.hpp (one contact, scalar),
// contact_kernel_avx2.hpp (four contacts in AVX2 lanes) and integration.hpp (leapfrog), and the
// statically typed laws of one effect in effect_laws.hpp.

#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <variant>
#include <vector>

#include "bondlab/dem/engine.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define BONDLAB_DEM_AVX2 1
#include <immintrin.h>
#endif

#ifdef _OPENMP
#include <omp.h>
#else
// Without OpenMP the engine runs one range on the calling thread.
inline int omp_get_max_threads() { return 1; }
inline int omp_get_thread_num() { return 0; }
inline int omp_get_num_threads() { return 1; }
#endif

namespace bondlab::dem::engine_detail {

namespace cl = bondlab::contactlaw;

// Below this many items a loop runs on one thread: fork/join costs more than it saves.
inline constexpr std::int64_t kParallelMinimum = 2048;

inline double now_seconds() noexcept {
#ifdef _OPENMP
  return omp_get_wtime();
#else
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
#endif
}

// Steps between two updates of the threads' work shares from their measured times.
inline constexpr int kBalanceSteps = 200;

// Discs walked and integrated at a time, just after they are prepared, so that a block's arrays
// (about 500 bytes a disc) are still in cache for the walk and the integration. Measured on the
// tiled LAMMPS problem (dem_bench --mode sizes): at 504,000 discs 4,096 gave 2.85-3.08e7
// particle-steps/s against 2.18-2.50e7 in three sweeps; a range of 5,040 discs cut into blocks
// ran about 3 % slower than in one (the arrays are in cache anyway), so a range of up to two
// blocks is one block (not with a lane ring, which holds one block and its reach: step.cpp).
inline constexpr std::int32_t kFusedDiscs = 4096;

// The sort key of pair (i, j) in the Verlet list: (i, j) in lexicographic order.
inline std::int64_t pair_key(std::int32_t i, std::int32_t j) noexcept {
  return (static_cast<std::int64_t>(i) << 32) | static_cast<std::int64_t>(static_cast<std::uint32_t>(j));
}

// Dashpot coefficient 2β√(k_wall·m) of a free disc against a wall [N·s/m] (1/m = inv_mass > 0).
inline double wall_dashpot(double beta, double k_wall, double inv_mass) noexcept {
  return 2.0 * beta * std::sqrt(k_wall / inv_mass);
}

template <class T>
std::size_t bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

// Software prefetch ahead of the streams of a bed too large for the cache. The hardware prefetcher
// stops at each 4 KiB page, so every page of each of the about twenty arrays a step streams began
// with a miss to memory (the samples' stalls sat on the first loads of the pairs' states and
// dashpot coefficients). On a bed that fits in the cache prefetching is only more instructions
// (about 2 % slower at 5,040 discs), so it is for large beds alone.
//
// The address of base[index], which may lie past the array's end (a prefetch does not fault):
// computed as an integer, not by pointer arithmetic beyond the array.
template <class T>
inline const void* address_of(const T* base, std::ptrdiff_t index) {
  return reinterpret_cast<const void*>(reinterpret_cast<std::uintptr_t>(base) +
                                       static_cast<std::uintptr_t>(index) * sizeof(T));
}
template <class T>
inline void prefetch(const T* base, std::ptrdiff_t index) {
  __builtin_prefetch(address_of(base, index), 0, 3);
}
template <class T>
inline void prefetch_write(const T* base, std::ptrdiff_t index) {
  __builtin_prefetch(address_of(base, index), 1, 3);
}

// A contact's state to and from its record form (ExtendedState, a superset of every law's State).
template <class State>
cl::ExtendedState to_record(const State& s) {
  cl::ExtendedState e;
  static_cast<cl::BondState&>(e) = static_cast<const cl::BondState&>(s);
  if constexpr (std::is_same_v<State, cl::ExtendedState>) e = s;
  return e;
}
template <class State>
State from_record(const cl::ExtendedState& e) {
  if constexpr (std::is_same_v<State, cl::ExtendedState>) {
    return e;
  } else {
    return static_cast<const cl::BondState&>(e);  // the base law keeps no further history
  }
}

}  // namespace bondlab::dem::engine_detail

namespace bondlab::dem {

template <class F>
decltype(auto) Engine::with_law(F&& f) {
  return std::visit(
      [&](const auto& law) -> decltype(auto) {
        using State = typename std::decay_t<decltype(law)>::State;
        return f(law, std::get<History<State>>(history_));
      },
      law_);
}

template <class F>
decltype(auto) Engine::with_law(F&& f) const {
  return std::visit(
      [&](const auto& law) -> decltype(auto) {
        using State = typename std::decay_t<decltype(law)>::State;
        return f(law, std::get<History<State>>(history_));
      },
      law_);
}

}  // namespace bondlab::dem
