// Where the embedded mesh's thin triangles come from, and how many of them
// no choice of cone apex could avoid. A diagnostic for the triangle quality
// of the embedded mesh (docs/self-intersections.md), not a benchmark: it
// prints one table per input and exits 0.
//
//   isoray_census_thin_triangles [--diagonal] [--adaptive TOL] [--sub N] [--min-depth D] SPEC ISO
//
// A triangle is thin when its smallest angle is under 10°. A *cone*
// triangle joins an apex (a cell's vertex, or a coarse leaf's vertex in the
// adaptive mesh) to a chord between two edge crossings on the apex's cell or
// leaf boundary. Any apex strictly inside that cell or leaf keeps its cone
// embedded, so the apex may move anywhere on its surface piece. The oracle
// samples that piece exactly (the trilinear field is linear along an
// axis-parallel line, so its root there is a surface point): N − 1 lines per
// axis per finest cell, through every finest cell of the box, keeping the
// points at least D finest cells inside the box (default 0.002, the least
// depth of an apex the meshers move for its cone). A cone
// triangle is *forced* thin when no sampled apex makes its chord's triangle
// 10° or more: then no apex on the piece could, up to the sampling.
//
// Uniform mode looks at the chord triangles of cells with one vertex (such a
// cell's diamonds split along a dual edge are counted as not cone, and the
// best apex is chosen for its chord triangles alone). Adaptive mode looks at
// coarse leaves, where every face is a cone triangle.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/adaptive/adaptive_contour.h"
#include "engine/cell/cell_field.h"
#include "engine/uniform/detail/fine_mesh.h"
#include "engine/uniform/dual_contour.h"
#include "engine/io/read_volume.h"
#include "engine/mesh/split_quads.h"

namespace {

using namespace isoray;
using Vec = Eigen::Vector3d;

const double kThinCosine = std::cos(10.0 * M_PI / 180.0);

bool thin(const Vec& a, const Vec& b, const Vec& c) {
    return max_angle_cosine(a, b, c) > kThinCosine;
}

//! The cone of one apex: its box in finest cells and its chords.
struct Cone {
    std::uint32_t apex = 0;
    std::array<int, 3> min{}, max{};  // [min, max) in finest cells
    std::vector<std::array<std::uint32_t, 2>> chords;
    std::vector<bool> chord_is_thin;  // the chord's triangle with the apex
};

//! Exact surface points on axis-parallel lines through every finest cell of
//! the box, `sub` − 1 lines per axis and cell, in world coordinates.
std::vector<Vec> sample_piece(const VolumeView& volume, double iso,
                              const std::array<int, 3>& lo,
                              const std::array<int, 3>& hi, int sub,
                              double min_depth) {
    std::vector<Vec> out;
    for (int k = lo[2]; k < hi[2]; ++k)
        for (int j = lo[1]; j < hi[1]; ++j)
            for (int i = lo[0]; i < hi[0]; ++i) {
                CellCorners c;
                c.isovalue = iso;
                for (int n = 0; n < 8; ++n) {
                    const auto& o = cube::kCornerOffset[n];
                    c.value[n] = volume.value(i + o[0], j + o[1], k + o[2]);
                }
                const CellValues t = relative_values(c);
                for (int axis = 0; axis < 3; ++axis)
                    for (int a = 1; a < sub; ++a)
                        for (int b = 1; b < sub; ++b) {
                            Vec p0, p1;
                            p0[axis] = 0.0;
                            p1[axis] = 1.0;
                            p0[(axis + 1) % 3] = p1[(axis + 1) % 3] = double(a) / sub;
                            p0[(axis + 2) % 3] = p1[(axis + 2) % 3] = double(b) / sub;
                            const double g0 = trilinear(t, p0), g1 = trilinear(t, p1);
                            if ((g0 < 0.0) == (g1 < 0.0)) continue;
                            const double s = g0 / (g0 - g1);
                            const Vec x = Vec(i, j, k) + (1.0 - s) * p0 + s * p1;
                            double depth = 1e300;
                            for (int d = 0; d < 3; ++d)
                                depth = std::min({depth, x[d] - lo[d], hi[d] - x[d]});
                            if (depth >= min_depth) out.push_back(volume.to_world(x));
                        }
            }
    return out;
}

struct Counts {
    std::size_t triangles = 0, thin = 0;
    std::size_t cone = 0, cone_thin = 0, cone_forced = 0, cone_best_apex = 0;
    std::size_t other_thin = 0;
};

//! Fills cone_forced and cone_best_apex: per cone, the thin triangles with
//! the apex the fewest of them would leave (the best single sampled point).
void run_oracle(const VolumeView& volume, double iso, const IndexedMesh& mesh,
                std::vector<Cone>& cones, int sub, double min_depth, Counts& n) {
    const auto& p = mesh.points_world;
    for (auto& cone : cones) {
        const auto samples = sample_piece(volume, iso, cone.min, cone.max, sub, min_depth);
        std::vector<bool> can_be_fat(cone.chords.size(), false);
        std::size_t best = 0;
        for (std::size_t h = 0; h < cone.chords.size(); ++h) {
            can_be_fat[h] = !cone.chord_is_thin[h];
            best += cone.chord_is_thin[h];
        }
        for (const Vec& w : samples) {
            std::size_t thin_here = 0;
            for (std::size_t h = 0; h < cone.chords.size(); ++h) {
                const bool t = thin(w, p[cone.chords[h][0]], p[cone.chords[h][1]]);
                thin_here += t;
                if (!t) can_be_fat[h] = true;
            }
            best = std::min(best, thin_here);
        }
        for (std::size_t h = 0; h < cone.chords.size(); ++h)
            n.cone_forced += cone.chord_is_thin[h] && !can_be_fat[h];
        n.cone_best_apex += best;
    }
}

//! Sorts triangles into cones (apex accepted by `apex_box`) and the rest.
template <class ApexBox>
std::vector<Cone> gather(const IndexedMesh& mesh, const std::vector<bool>& crossing,
                         ApexBox&& apex_box, Counts& n) {
    std::unordered_map<std::uint32_t, std::size_t> index;
    std::vector<Cone> cones;
    const auto& p = mesh.points_world;
    for (const auto& t : mesh.triangles) {
        const bool is_thin = thin(p[t[0]], p[t[1]], p[t[2]]);
        ++n.triangles;
        n.thin += is_thin;
        int apex_slot = -1, crossings = 0;
        for (int s = 0; s < 3; ++s) {
            if (crossing[t[s]]) ++crossings;
            else apex_slot = s;
        }
        Cone probe;
        if (crossings == 2 && apex_box(t[apex_slot], probe)) {
            auto [it, fresh] = index.try_emplace(t[apex_slot], cones.size());
            if (fresh) {
                probe.apex = t[apex_slot];
                cones.push_back(probe);
            }
            Cone& c = cones[it->second];
            c.chords.push_back({t[(apex_slot + 1) % 3], t[(apex_slot + 2) % 3]});
            c.chord_is_thin.push_back(is_thin);
            ++n.cone;
            n.cone_thin += is_thin;
        } else {
            n.other_thin += is_thin;
        }
    }
    return cones;
}

void print(const std::string& what, const Counts& n) {
    const auto pct = [&](std::size_t x) { return 100.0 * double(x) / double(std::max<std::size_t>(n.triangles, 1)); };
    std::printf("## %s\n\n", what.c_str());
    std::printf("| triangles | thin (< 10°) | cone triangles | thin cone | forced thin cone | thin cone, best apex per cone | thin, not cone |\n");
    std::printf("|---:|---:|---:|---:|---:|---:|---:|\n");
    std::printf("| %zu | %zu (%.2f %%) | %zu | %zu | %zu | %zu | %zu |\n\n", n.triangles, n.thin,
                pct(n.thin), n.cone, n.cone_thin, n.cone_forced, n.cone_best_apex, n.other_thin);
}

}  // namespace

int main(int argc, char** argv) {
    PlacementMode placement = PlacementMode::Projected;
    double tolerance = -1.0;
    std::string rest_tol;
    int sub = 0;
    double min_depth = 0.002;
    std::vector<std::string> rest;
    for (int a = 1; a < argc; ++a) {
        const std::string s = argv[a];
        if (s == "--diagonal") placement = PlacementMode::Diagonal;
        else if (s == "--adaptive" && a + 1 < argc) tolerance = std::stod(rest_tol = argv[++a]);
        else if (s == "--sub" && a + 1 < argc) sub = std::stoi(argv[++a]);
        else if (s == "--min-depth" && a + 1 < argc) min_depth = std::stod(argv[++a]);
        else rest.push_back(s);
    }
    if (rest.size() != 2) {
        std::fprintf(stderr, "usage: %s [--diagonal] [--adaptive TOL] [--sub N] [--min-depth D] SPEC ISO\n", argv[0]);
        return 2;
    }
    const auto loaded = read_volume(rest[0], {});
    const VolumeView volume = loaded.volume.view();
    const double iso = std::stod(rest[1]);
    Counts n;
    if (tolerance < 0.0) {
        DualContourParams p;
        p.isovalue = iso;
        p.placement = placement;
        const auto r = detail::dual_contour_with_cells(volume, p);
        std::vector<bool> crossing(r.mesh.points_world.size());
        std::unordered_map<std::int64_t, int> per_cell;
        for (std::size_t v = 0; v < crossing.size(); ++v) {
            crossing[v] = r.vertex_edge[v] != detail::kNoEdge;
            if (!crossing[v] && r.vertex_cell[v] != detail::kNoCell) ++per_cell[r.vertex_cell[v]];
        }
        const int nx = volume.dims().x() - 1, ny = volume.dims().y() - 1;
        auto cones = gather(r.mesh, crossing, [&](std::uint32_t v, Cone& c) {
            const std::int64_t cell = r.vertex_cell[v];
            if (cell == detail::kNoCell || per_cell[cell] != 1) return false;
            c.min = {int(cell % nx), int(cell / nx % ny), int(cell / nx / ny)};
            c.max = {c.min[0] + 1, c.min[1] + 1, c.min[2] + 1};
            return true;
        }, n);
        run_oracle(volume, iso, r.mesh, cones, sub > 0 ? sub : 16, min_depth, n);
        print(rest[0] + " iso " + rest[1] + ", uniform", n);
    } else {
        AdaptiveContourParams p;
        p.isovalue = iso;
        p.tolerance = tolerance;
        p.placement = placement;
        const auto r = adaptive_contour(volume, p);
        const int depth = r.tree.depth();
        std::vector<bool> crossing(r.mesh.points_world.size());
        for (std::size_t v = 0; v < crossing.size(); ++v) crossing[v] = r.vertex_leaf[v] == kNoLeaf;
        const auto leaves = r.tree.leaves();
        const auto dims = volume.dims();
        auto cones = gather(r.mesh, crossing, [&](std::uint32_t v, Cone& c) {
            const auto& key = leaves[r.vertex_leaf[v]];
            if (key.level >= depth) return false;
            const auto box = octree::box_finest(key, depth);
            for (int a = 0; a < 3; ++a) {
                c.min[a] = std::max(int(box.min[a]) + r.lo, 0);
                c.max[a] = std::min(int(box.max[a]) + r.lo, dims[a] - 1);
            }
            return true;
        }, n);
        run_oracle(volume, iso, r.mesh, cones, sub > 0 ? sub : 4, min_depth, n);
        print(rest[0] + " iso " + rest[1] + ", adaptive, tolerance " + rest_tol, n);
    }
    return 0;
}
