#include "brush.h"

#include <algorithm>
#include <cmath>

#include "engine/exceptions.h"

namespace sculpt {

const char* name(Mode m) {
    switch (m) {
        case Mode::Add: return "add";
        case Mode::Subtract: return "subtract";
        case Mode::Smooth: return "smooth";
        case Mode::Set: return "set";
    }
    return "?";
}

const char* name(Shape s) { return s == Shape::Sphere ? "sphere" : "box"; }

double shape_distance(const Brush& b, const Eigen::Vector3d& p) {
    if (b.shape == Shape::Sphere) return b.radius - (p - b.centre).norm();
    // The box's exact distance: outside, to its nearest point; inside, to
    // its nearest face.
    const Eigen::Vector3d q = (p - b.centre).cwiseAbs() - b.half;
    const double outside = q.cwiseMax(0.0).norm();
    const double inside = std::min(q.maxCoeff(), 0.0);
    return -(outside + inside);
}

double smooth_min(double a, double b, double k) {
    if (k <= 0) return std::min(a, b);
    const double h = std::max(k - std::abs(a - b), 0.0) / k;
    return std::min(a, b) - h * h * k / 4;
}

isoray::SampleBox reach(const Brush& b, double truncation) {
    const Eigen::Vector3d extent =
        b.shape == Shape::Sphere ? Eigen::Vector3d::Constant(b.radius) : b.half;
    const double grow = b.mode == Mode::Smooth ? 0.0
                        : b.mode == Mode::Set  ? truncation
                                               : truncation + b.blend;
    const Eigen::Vector3d lo = b.centre - extent - Eigen::Vector3d::Constant(grow);
    const Eigen::Vector3d hi = b.centre + extent + Eigen::Vector3d::Constant(grow);
    isoray::SampleBox box;
    for (int a = 0; a < 3; ++a) {
        // Bounded first, so that far-out brushes cannot overflow an int.
        const double l = std::clamp(std::ceil(lo[a]), -1e9, 1e9);
        const double h = std::clamp(std::floor(hi[a]), -1e9, 1e9);
        box.lo[a] = int(l);
        box.dims[a] = std::max(0, int(h) - int(l) + 1);
    }
    return box;
}

void check(const Brush& b, double truncation) {
    if (!b.centre.allFinite()) throw isoray::UsageError("the brush's centre must be finite");
    if (b.shape == Shape::Sphere && !(b.radius > 0 && b.radius <= 1e6))
        throw isoray::UsageError("a sphere's radius must be in (0, 1e6] voxels");
    if (b.shape == Shape::Box && !((b.half.array() > 0).all() && (b.half.array() <= 1e6).all()))
        throw isoray::UsageError("a box's half extents must be in (0, 1e6] voxels");
    if (!(b.blend >= 0 && b.blend <= truncation))
        throw isoray::UsageError("blend must be 0 to the field's truncation (" +
                                 std::to_string(truncation) + " voxels)");
    if (!(b.strength > 0 && b.strength <= 1))
        throw isoray::UsageError("strength must be in (0, 1]");
}

}  // namespace sculpt
