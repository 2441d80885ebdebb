#pragma once
// Physical ranges of the DEM's inputs and state (docs/dem.md, "Validation"). A value outside its
// range is refused before any computation, naming the key or the file and dataset: a negative
// density, a damping that makes the integrator unstable or a confining stress that squeezes discs
// into each other would otherwise run for hours, hang or return a void ratio below zero.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "bondlab/dem/biaxial.hpp"
#include "bondlab/dem/config.hpp"
#include "bondlab/dem/particles.hpp"
#include "bondlab/dem/state.hpp"
#include "bondlab/dem/walls.hpp"

namespace bondlab::dem {

// A contact force of about σ·d·thickness compresses a disc pair by δ = F/k_n, so σ·thickness/k_n
// estimates the relative overlap δ/d. Above this the discs interpenetrate and the sample's void
// ratio and height lose their meaning (the paper's 200 kPa gives 1.3e-3).
inline constexpr double kMaxRelativeOverlap = 0.05;
// Loaded samples: every radius lies within this factor of the configured grading
// [d_min/2, d_max/2] (a disc of 1 m among 7.6 mm ones is a corrupted file, not a sample).
inline constexpr double kRadiusTolerance = 1.5;

// Throws InputError naming the first key whose value is outside its documented range.
void validate_config(const Config& config);
// Stresses only (σ3 may come from --sigma3 after the configuration was read).
void validate_stresses(const Config& config);

// A state read from `file`: finite positions, velocities and radii, radii positive and within the
// configuration's grading, discs inside the walls, walls in order. Throws InputError naming the
// file, the dataset and the disc index.
void validate_loaded_state(const EngineState& state, const Config& config, const std::string& file);

// The first disc whose position, velocity or rotation is not finite, or nullopt. Cheap enough to run
// every few hundred steps.
[[nodiscard]] std::optional<std::size_t> first_non_finite(const Particles& particles);

// Stops a run whose state became impossible: non-finite discs or walls, walls that crossed, or a
// void ratio below zero. Throws std::runtime_error naming the step and time (exit code 1).
void check_physical_state(const Particles& particles, const Walls& walls, std::int64_t step, double time);

// A biaxial test's time series before it is written: every row finite and a void ratio above zero.
// Throws std::runtime_error naming the first impossible row's step (exit code 1): an impossible
// state is an error, never a result.
void check_series_is_physical(const std::vector<SeriesRow>& series);

}  // namespace bondlab::dem
