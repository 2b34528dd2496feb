#pragma once
// Independent topology reference for the trilinear interpolant of a volume:
// digital topology of a dense trilinear up-sampling (Etiene et al., "Topology
// Verification for Isosurface Extraction", TVCG 2012, use the same idea).
//
// The volume is up-sampled by `s` per axis (fine sample (I,J,K) is the
// trilinear interpolant at coarse index (I/s, J/s, K/s)); a fine sample is
// positive iff its value ≥ iso. The positive set P is taken as the cubical
// complex spanned by positive samples (vertices, 6-adjacent pairs, squares,
// cubes with all corners positive), so
//   χ(P) = V − E + F − C      and P's components use 6-adjacency;
// the negative set uses the complementary 26-adjacency, and everything
// outside the volume counts as negative. For surfaces closed inside the
// volume (e.g. a volume with a low border) each surface component separates
// two regions and the regions form a tree, so
//   surface components = comps(P) + comps(N) − 1,   χ(surface) = 2 χ(P).
// Near-tangent configurations can differ at finite s; callers compare two
// resolutions and only trust answers that agree.
//
// This file does not use any isoray extraction code.

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "engine/volume/volume.h"

namespace isoray::test {

struct DigitalTopology {
    long positive_components = 0;
    long negative_components = 0;  // including the outside
    long euler_positive = 0;       // χ(P)
    long surface_components() const {
        return positive_components + negative_components - 1;
    }
    long surface_euler() const { return 2 * euler_positive; }
    bool operator==(const DigitalTopology&) const = default;
};

//! \pre every dimension of v is at least 2.
inline DigitalTopology trilinear_topology(const VolumeView& v, double iso,
                                          int s) {
    const long nx = (v.dims().x() - 1) * s + 1;
    const long ny = (v.dims().y() - 1) * s + 1;
    const long nz = (v.dims().z() - 1) * s + 1;
    std::vector<std::uint8_t> pos(std::size_t(nx * ny * nz), 0);
    auto at = [&](long i, long j, long k) {
        return std::size_t((k * ny + j) * nx + i);
    };
    // Coarse values as doubles once; each fine sample is interpolated in
    // the cell that owns it (the last fine sample of an axis belongs to the
    // last cell), so every sample is computed exactly once.
    const long cx = v.dims().x(), cy = v.dims().y(), cz = v.dims().z();
    std::vector<double> coarse(std::size_t(cx * cy * cz));
    for (long k = 0; k < cz; ++k)
        for (long j = 0; j < cy; ++j)
            for (long i = 0; i < cx; ++i)
                coarse[std::size_t((k * cy + j) * cx + i)] =
                    v.value(int(i), int(j), int(k));
    auto cval = [&](long i, long j, long k) {
        return coarse[std::size_t((k * cy + j) * cx + i)];
    };
    for (long K = 0; K < nz; ++K) {
        const long ck = std::min(K / s, cz - 2);
        const double w = double(K - ck * s) / s;
        for (long J = 0; J < ny; ++J) {
            const long cj = std::min(J / s, cy - 2);
            const double vv = double(J - cj * s) / s;
            for (long I = 0; I < nx; ++I) {
                const long ci = std::min(I / s, cx - 2);
                const double u = double(I - ci * s) / s;
                // Nested linear interpolation, as the trilinear definition.
                const double x00 = cval(ci, cj, ck) +
                                   u * (cval(ci + 1, cj, ck) - cval(ci, cj, ck));
                const double x10 =
                    cval(ci, cj + 1, ck) +
                    u * (cval(ci + 1, cj + 1, ck) - cval(ci, cj + 1, ck));
                const double x01 =
                    cval(ci, cj, ck + 1) +
                    u * (cval(ci + 1, cj, ck + 1) - cval(ci, cj, ck + 1));
                const double x11 = cval(ci, cj + 1, ck + 1) +
                                   u * (cval(ci + 1, cj + 1, ck + 1) -
                                        cval(ci, cj + 1, ck + 1));
                const double y0 = x00 + vv * (x10 - x00);
                const double y1 = x01 + vv * (x11 - x01);
                pos[at(I, J, K)] = (y0 + w * (y1 - y0)) >= iso ? 1 : 0;
            }
        }
    }

    DigitalTopology t;
    // χ(P) of the cubical complex.
    long V = 0, E = 0, F = 0, C = 0;
    auto p = [&](long i, long j, long k) -> bool {
        return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz &&
               pos[at(i, j, k)];
    };
    for (long k = 0; k < nz; ++k)
        for (long j = 0; j < ny; ++j)
            for (long i = 0; i < nx; ++i) {
                if (!p(i, j, k)) continue;
                ++V;
                const bool x = p(i + 1, j, k), y = p(i, j + 1, k),
                           z = p(i, j, k + 1);
                E += x + y + z;
                const bool xy = x && y && p(i + 1, j + 1, k);
                const bool yz = y && z && p(i, j + 1, k + 1);
                const bool xz = x && z && p(i + 1, j, k + 1);
                F += xy + yz + xz;
                C += xy && z && p(i + 1, j, k + 1) && p(i, j + 1, k + 1) &&
                     p(i + 1, j + 1, k + 1);
            }
    t.euler_positive = V - E + F - C;

    // Components: label 0 = unvisited. Positive with 6-adjacency, negative
    // with 26-adjacency plus one virtual outside node joining every negative
    // sample on the volume's boundary.
    std::vector<std::uint8_t> seen(pos.size(), 0);
    std::vector<long> stack;
    auto flood = [&](long start, bool positive) {
        stack.clear();
        stack.push_back(start);
        seen[std::size_t(start)] = 1;
        while (!stack.empty()) {
            const long idx = stack.back();
            stack.pop_back();
            const long i = idx % nx, j = (idx / nx) % ny, k = idx / (nx * ny);
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int manhattan = std::abs(dx) + std::abs(dy) +
                                              std::abs(dz);
                        if (manhattan == 0) continue;
                        if (positive && manhattan != 1) continue;
                        const long a = i + dx, b = j + dy, c = k + dz;
                        if (a < 0 || b < 0 || c < 0 || a >= nx || b >= ny ||
                            c >= nz)
                            continue;
                        const std::size_t q = at(a, b, c);
                        if (seen[q] || bool(pos[q]) != positive) continue;
                        seen[q] = 1;
                        stack.push_back(long(q));
                    }
        }
    };
    // The outside region first: every negative boundary sample belongs to it.
    for (long k = 0; k < nz; ++k)
        for (long j = 0; j < ny; ++j)
            for (long i = 0; i < nx; ++i) {
                const bool boundary = i == 0 || j == 0 || k == 0 ||
                                      i == nx - 1 || j == ny - 1 ||
                                      k == nz - 1;
                const std::size_t q = at(i, j, k);
                if (boundary && !pos[q] && !seen[q]) {
                    flood(long(q), false);
                }
            }
    t.negative_components = 1;  // the outside, even if no sample is in it
    for (std::size_t q = 0; q < pos.size(); ++q) {
        if (seen[q]) continue;
        flood(long(q), bool(pos[q]));
        if (pos[q]) ++t.positive_components;
        else ++t.negative_components;
    }
    return t;
}

//! The topology at resolutions s and 2s if both agree, else nullopt.
inline std::optional<DigitalTopology> stable_trilinear_topology(
    const VolumeView& v, double iso, int s) {
    const DigitalTopology a = trilinear_topology(v, iso, s);
    const DigitalTopology b = trilinear_topology(v, iso, 2 * s);
    if (a == b) return a;
    return std::nullopt;
}

//! Does the lattice reference confirm `expected`? Resolutions s, 2s, 4s, …
//! up to s_max: the answer is the finest one computed. Coarser lattices miss
//! thin necks near saddles (seen on random fields: s = 16 and 32 agreeing on
//! a wrong χ that s = 64 corrects), so a disagreement is only final once the
//! finest resolution disagrees too; agreement at two consecutive
//! resolutions ends the search early.
struct LatticeVerdict {
    bool confirmed = false;
    int resolution = 0;  // the finest s computed
    DigitalTopology topology;
};

inline LatticeVerdict lattice_confirms(const VolumeView& v, double iso,
                                       long components, long euler, int s,
                                       int s_max) {
    LatticeVerdict out;
    std::optional<DigitalTopology> previous;
    for (int r = s; r <= s_max; r *= 2) {
        const DigitalTopology t = trilinear_topology(v, iso, r);
        out.resolution = r;
        out.topology = t;
        const bool matches = t.surface_components() == components &&
                             t.surface_euler() == euler;
        if (matches && previous && *previous == t) {
            out.confirmed = true;
            return out;
        }
        previous = t;
    }
    out.confirmed = out.topology.surface_components() == components &&
                    out.topology.surface_euler() == euler;
    return out;
}

}  // namespace isoray::test
