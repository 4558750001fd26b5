#pragma once
//! The names of the datasets a run writes (layout: docs/OUTPUT.md), spelled once: the writer
//! (Output.cpp, run/Runner.cpp) and every reader of the files (analysis/) use these, so a renamed
//! dataset cannot leave a reader looking for the old name.
#include <string_view>

namespace riser::io::names {

//! The group of the field frames; its attributes width, height, ny, nz give the grid.
inline constexpr const char* kFields = "/fields";
//! The field frames, [frame][z][y].
inline constexpr const char* kSolidFraction = "/fields/solid_fraction";
inline constexpr const char* kGasVelocityY = "/fields/gas_velocity_y";
inline constexpr const char* kGasVelocityZ = "/fields/gas_velocity_z";
inline constexpr const char* kPressure = "/fields/pressure";
inline constexpr const char* kParticleVelocityZ = "/fields/particle_velocity_z";
inline constexpr const char* kParticleCount = "/fields/particle_count";
inline constexpr const char* kParticleVelocityY = "/fields/particle_velocity_y";
//! The time of each field frame [s].
inline constexpr const char* kFieldTime = "/fields/time";

//! The time series, one value per sample.
inline constexpr const char* kSeriesTime = "/series/time";
inline constexpr const char* kTemperatureTranslational = "/series/temperature_translational";
inline constexpr const char* kTemperatureRotational = "/series/temperature_rotational";
inline constexpr const char* kKineticEnergy = "/series/kinetic_energy";
inline constexpr const char* kSimpleResidual = "/series/simple_residual";
inline constexpr const char* kStep = "/series/step";
inline constexpr const char* kParticlesInDomain = "/series/particles_in_domain";
inline constexpr const char* kInjected = "/series/injected";
inline constexpr const char* kLeftTop = "/series/left_top";
inline constexpr const char* kLeftBottom = "/series/left_bottom";
inline constexpr const char* kCollisions = "/series/collisions";
inline constexpr const char* kWallCollisions = "/series/wall_collisions";
inline constexpr const char* kSubcycledCells = "/series/subcycled_cells";
inline constexpr const char* kNanbuViolations = "/series/nanbu_violations";
inline constexpr const char* kFlooredCells = "/series/floored_cells";
inline constexpr const char* kSimpleIterations = "/series/simple_iterations";
inline constexpr const char* kUnconvergedSteps = "/series/unconverged_steps";

//! A dataset's name within its group ("solid_fraction" of "/fields/solid_fraction"): the XDMF
//! index names its attributes so.
constexpr std::string_view leafName(std::string_view path) { return path.substr(path.rfind('/') + 1); }

}  // namespace riser::io::names
