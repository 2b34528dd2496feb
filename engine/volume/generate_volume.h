#pragma once
//! \file
//! \brief Analytic test volumes, addressable as input specs (`gen:torus:128`).
//!
//! Every generated field is sampled on an N³ float32 grid covering the cube
//! [-1, 1]³ in world units (spacing 2 / (N − 1), origin (−1, −1, −1)), and is
//! oriented so that the **inside is positive** (value ≥ iso), like a density
//! volume: extracted meshes then have outward normals.
//!
//! Spec grammar: `gen:NAME[:N][:key=value]...`, N = samples per axis
//! (default 64, 2 ≤ N ≤ 1024). Names and their keys:
//! | name | field (p in world units) | default iso | keys |
//! |---|---|---|---|
//! | sphere | r − ‖p‖ | 0 | r = 0.8 |
//! | torus | r − ‖(‖p_xy‖ − R, p_z)‖ | 0 | R = 0.6, r = 0.25 |
//! | marschner-lobb | Marschner & Lobb 1994, f_M = 6, α = 0.25 | 0.5 | – |
//! | tangle | −(x⁴ − 5x² + y⁴ − 5y² + z⁴ − 5z² + 11.8), x = 3p | 0 | – |
//! | gyroid | sin(2πx)cos(2πy) + sin(2πy)cos(2πz) + sin(2πz)cos(2πx), x = 2p | 0 | – |
//! | spheres | max of two spheres of radius r whose surfaces are `gap` voxels apart along x | 0 | r = 0.45, gap = 0.5 |
//! | random | i.i.d. uniform in [0, 1) from a SplitMix64 stream | 0.5 | seed = 1, border = 0/1, levels = 0 |
//!
//! `random` with `border=1` sets every boundary sample to 0 (below any iso in
//! (0, 1)), so all its surfaces are closed inside the volume. `levels=L > 0`
//! rounds every value down to a multiple of 1/L, so that samples equal
//! isovalues such as 0.5 exactly (for tie tests).

#include <map>
#include <string>
#include <string_view>

#include "engine/volume/volume.h"

namespace isoray {

struct GeneratedVolume {
    Volume volume;
    double default_isovalue = 0.0;  //!< field units
    std::string name;               //!< canonical generator name
};

//! Samples per axis when a spec gives none.
inline constexpr int kDefaultGeneratedSamples = 64;
//! Largest N a spec may give: 1024³ float32 samples are 4 GiB, and a larger
//! N is far more likely a typo than a wish for a bigger test volume.
inline constexpr int kMaxGeneratedSamples = 1024;

//! A parsed generator spec.
struct GeneratorSpec {
    std::string name;                      //!< canonical generator name
    int n = kDefaultGeneratedSamples;      //!< samples per axis
    std::map<std::string, double> keys{};  //!< every key, defaults filled in
};

//! Parses and checks `spec` without generating anything, so that callers
//! (and fuzzers) can look at N before N³ samples are allocated.
//! \throw InvalidInput for a spec not starting with "gen:", an unknown
//!        name or key, an N outside [2, kMaxGeneratedSamples], a value that
//!        is not a finite number, or a `random` seed or levels that is not
//!        a non-negative integer.
GeneratorSpec parse_generator_spec(std::string_view spec);

//! True if `spec` starts with "gen:".
bool is_generator_spec(std::string_view spec);

//! Builds the volume described by `spec`.
//! \throw InvalidInput as `parse_generator_spec`, before any allocation.
GeneratedVolume generate_volume(std::string_view spec);

//! The analytic field of a generator spec at world point p (exact, not
//! sampled), for tests and accuracy scoring. `random` has no analytic field.
//! \throw InvalidInput for `random` or an unknown name.
double generator_field(std::string_view spec, const Eigen::Vector3d& p_world);

}  // namespace isoray
