#pragma once
// Edit brushes on a signed field (positive inside the solid, in voxels,
// truncated to ±truncation): add and subtract a shape with a smooth blend,
// blur the field locally, or write a shape's signed distance.
//
//   add       f' = smax(f, s, k) = −smin(−f, −s, k)
//   subtract  f' = smin(f, −s, k)
//   set       f' = s
//   smooth    f' = f + w·(blur(f) − f),  w = strength·(1 − t²)², t < 1
//
// s is the shape's signed distance (positive inside), k the blend radius
// (voxels), smin the polynomial smooth minimum min(a, b) − h²k/4 with
// h = max(k − |a − b|, 0)/k (equal to min(a, b) where |a − b| ≥ k), blur
// the mean of the 3 × 3 × 3 samples around (those in the grid), and t the
// position's distance from the centre in the shape's own measure (|p − c|/r
// for a sphere, max |p_i − c_i|/h_i for a box). Every result is clamped to
// ±truncation and stored as float32.

#include <Eigen/Core>
#include <string>

#include "engine/volume/sample_source.h"

namespace sculpt {

enum class Mode { Add, Subtract, Smooth, Set };
enum class Shape { Sphere, Box };

struct Brush {
    Mode mode = Mode::Subtract;
    Shape shape = Shape::Sphere;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // voxels (sample coordinates)
    double radius = 4;                                 // sphere, voxels
    Eigen::Vector3d half = Eigen::Vector3d::Constant(4);  // box half extents, voxels
    double blend = 0;     // add, subtract: voxels, 0 ≤ blend ≤ the truncation
    double strength = 1;  // smooth: (0, 1], the blur's share at the centre
};

const char* name(Mode m);
const char* name(Shape s);

// The shape's signed distance at p (voxels, positive inside).
double shape_distance(const Brush& b, const Eigen::Vector3d& p);

// The polynomial smooth minimum above (k = 0: min).
double smooth_min(double a, double b, double k);

// The samples the brush can change on a field truncated to ±truncation:
// the shape's bounds grown by truncation + blend (add, subtract),
// truncation (set) or nothing (smooth), rounded out to samples. Not
// clipped to any grid.
isoray::SampleBox reach(const Brush& b, double truncation);

// Throws isoray::UsageError naming what is wrong: a radius, half extent,
// blend or strength out of range, or a non-finite centre.
void check(const Brush& b, double truncation);

}  // namespace sculpt
