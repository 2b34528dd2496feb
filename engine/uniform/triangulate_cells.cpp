#include "engine/uniform/triangulate_cells.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <unordered_map>
#include <utility>

#include "engine/cell/cell_field.h"
#include "engine/cell/classify_cell.h"
#include "engine/cell/cube.h"
#include "engine/mesh/split_quads.h"
#include <cstdlib>

namespace isoray {
namespace {

// Depth (cell units) below which a cell vertex counts as on the boundary.
constexpr double kShallow = 1e-9;
// Edge crossings are kept this far (edge units) from the edge's ends, so
// that the crossings around a sample equal to iso stay distinct.
constexpr double kEdgeEndMargin = 1e-7;
// A virtual face point must lie this far (cell units) inside its face.
constexpr double kFaceMargin = 1e-9;

struct CellInfo {
    CellTopology topo;
    CellValues t{};
    //! Global id of the vertex of the component crossing each cut edge;
    //! -1 where the edge is not cut or its component has several loops.
    std::array<std::int32_t, 12> edge_vertex{};
};

class Triangulator {
public:
    Triangulator(const VolumeView& v, const TriangulateCellsParams& p)
        : view_(v), params_(p), n_(v.dims()) {}

    TriangulateCellsResult run() {
        for (int k = 0; k < n_.z(); ++k)
            for (int j = 0; j < n_.y(); ++j)
                for (int i = 0; i < n_.x(); ++i)
                    for (int a = 0; a < 3; ++a) edge(i, j, k, a);
        out_.mesh.points_world.reserve(grid_.size());
        for (const auto& g : grid_)
            out_.mesh.points_world.push_back(view_.to_world(g));
        return std::move(out_);
    }

private:
    double sample(int i, int j, int k) const {
        return view_.value(i, j, k) - params_.isovalue;
    }
    bool positive(int i, int j, int k) const { return sample(i, j, k) >= 0; }
    bool is_cell(const Eigen::Vector3i& o) const {
        return o.x() >= 0 && o.y() >= 0 && o.z() >= 0 && o.x() < n_.x() - 1 &&
               o.y() < n_.y() - 1 && o.z() < n_.z() - 1;
    }
    std::int64_t cell_id(const Eigen::Vector3i& o) const {
        return o.x() + std::int64_t(n_.x() - 1) *
                           (o.y() + std::int64_t(n_.y() - 1) * o.z());
    }
    std::uint64_t edge_key(const Eigen::Vector3i& p, int a) const {
        return (std::uint64_t(p.x()) +
                std::uint64_t(n_.x()) *
                    (std::uint64_t(p.y()) + std::uint64_t(n_.y()) *
                                                std::uint64_t(p.z()))) *
                   3 +
               std::uint64_t(a);
    }

    std::int32_t add_vertex(const Eigen::Vector3d& grid, std::int64_t cell) {
        grid_.push_back(grid);
        out_.vertex_cell.push_back(cell);
        return std::int32_t(grid_.size() - 1);
    }

    const CellInfo& cell(const Eigen::Vector3i& o) {
        const std::int64_t id = cell_id(o);
        if (auto it = cells_.find(id); it != cells_.end()) return it->second;
        CellInfo info;
        CellCorners corners;
        corners.isovalue = params_.isovalue;
        for (int q = 0; q < 8; ++q) {
            const auto& d = cube::kCornerOffset[std::size_t(q)];
            corners.value[std::size_t(q)] =
                view_.value(o.x() + d[0], o.y() + d[1], o.z() + d[2]);
            info.t[std::size_t(q)] =
                corners.value[std::size_t(q)] - params_.isovalue;
        }
        info.topo = classify_cell(corners);
        info.edge_vertex.fill(-1);
        PlacementParams pp;
        pp.mode = params_.placement;
        const CellPoints pts = place_cell_points(corners, info.topo, pp);
        bool tunnel = false;
        for (int c = 0; c < info.topo.component_count; ++c) {
            const CellComponent& comp = info.topo.components[std::size_t(c)];
            if (comp.loop_count != 1) {
                tunnel = true;
                continue;
            }
            const int loop = comp.loops[0];
            int chosen = -1;
            for (int q = 0; q < pts.count && chosen < 0; ++q) {
                const CellPoint& p = pts.points[std::size_t(q)];
                if (p.component != c || p.is_ring) continue;
                if (params_.placement == PlacementMode::Projected &&
                    p.loop != loop)
                    continue;
                chosen = q;
            }
            if (chosen < 0) continue;  // leaves a hole; found by tests
            const Eigen::Vector3d local = pts.points[std::size_t(chosen)].p_local;
            const double depth = std::min(
                {local.minCoeff(), 1.0 - local.maxCoeff()});
            out_.stats.shallow_vertices += depth < kShallow;
            const std::int32_t v =
                add_vertex(o.cast<double>() + local, id);
            ++out_.stats.cell_vertices;
            for (int e = 0; e < 12; ++e)
                if ((comp.edge_mask >> e) & 1) info.edge_vertex[std::size_t(e)] = v;
        }
        out_.stats.tunnel_cells += tunnel;
        return cells_.emplace(id, info).first->second;
    }

    // The exact crossing on grid edge (p, axis a), kept kEdgeEndMargin off
    // its ends.
    std::int32_t edge_point(const Eigen::Vector3i& p, int a) {
        const std::uint64_t key = edge_key(p, a);
        if (auto it = edge_points_.find(key); it != edge_points_.end())
            return it->second;
        Eigen::Vector3i q = p;
        q[a] += 1;
        const double v0 = sample(p.x(), p.y(), p.z());
        const double v1 = sample(q.x(), q.y(), q.z());
        const double t =
            std::clamp(v0 / (v0 - v1), kEdgeEndMargin, 1.0 - kEdgeEndMargin);
        Eigen::Vector3d g = p.cast<double>();
        g[a] += t;
        ++out_.stats.edge_points;
        return edge_points_[key] = add_vertex(g, -1);
    }

    // Local edge of cell o that is grid edge (p, a).
    static int local_edge(const Eigen::Vector3i& o, const Eigen::Vector3i& p,
                          int a) {
        const Eigen::Vector3i d = p - o;
        const int c0 = cube::corner_at(d.x(), d.y(), d.z());
        Eigen::Vector3i d1 = d;
        d1[a] += 1;
        return cube::edge_between(c0, cube::corner_at(d1.x(), d1.y(), d1.z()));
    }

    // The other cut edge of the face segment of `info` that leaves local
    // edge e across local face f.
    static int segment_end(const CellInfo& info, int e, int f) {
        const int l = info.topo.edge_loop[std::size_t(e)];
        const CellLoop& loop = info.topo.loops[std::size_t(l)];
        const int n = loop.edge_count;
        for (int i = 0; i < n; ++i) {
            if (loop.edges[std::size_t(i)] != e) continue;
            if (loop.faces[std::size_t(i)] == f)
                return loop.edges[std::size_t((i + 1) % n)];
            if (loop.faces[std::size_t((i + n - 1) % n)] == f)
                return loop.edges[std::size_t((i + n - 1) % n)];
        }
        return -1;
    }

    static Eigen::Vector3i edge_origin(const Eigen::Vector3i& o, int e) {
        const auto& d = cube::kCornerOffset[std::size_t(
            cube::kEdgeCorners[std::size_t(e)][0])];
        return o + Eigen::Vector3i(d[0], d[1], d[2]);
    }

    // How the diamond of a face segment (grid edges k1, k2; crossings p1,
    // p2) between cells lo and hi = lo + e_x (vertices v_lo, v_hi) is split:
    // true for the chord p1–p2, false for the dual edge v_lo–v_hi.
    bool chord_split(const Eigen::Vector3i& lo, int x, const CellInfo& lo_info,
                     std::uint64_t k1, std::uint64_t k2, std::int32_t v_lo,
                     std::int32_t v_hi, std::int32_t p1, std::int32_t p2) {
        const auto key = std::make_pair(std::min(k1, k2), std::max(k1, k2));
        if (auto it = chords_.find(key); it != chords_.end()) return it->second;
        const int f = 2 * x + 1;
        int cut = 0;
        for (int e : cube::kFaceEdges[std::size_t(f)])
            cut += (lo_info.topo.cut_edges >> e) & 1;
        bool chord = cut == 4 || force_chords_;
        const Eigen::Vector3d a = grid_[std::size_t(v_lo)];
        const Eigen::Vector3d b = grid_[std::size_t(v_hi)];
        if (!chord) {
            const double plane = lo[x] + 1.0;
            const double t = (plane - a[x]) / (b[x] - a[x]);
            const Eigen::Vector3d p = a + t * (b - a);
            const int u = (x + 1) % 3, w = (x + 2) % 3;
            chord = !(t > 0 && t < 1 && p[u] > lo[u] + kFaceMargin &&
                      p[u] < lo[u] + 1 - kFaceMargin &&
                      p[w] > lo[w] + kFaceMargin &&
                      p[w] < lo[w] + 1 - kFaceMargin);
        }
        if (!chord && !force_dual_) {
            // Both splits are embedded: keep the one with the larger
            // smallest angle (quad a, p1, b, p2; a–b is the dual edge).
            chord = !splits_along_ac(a, grid_[std::size_t(p1)], b,
                                     grid_[std::size_t(p2)]);
        }
        if (chord) ++out_.stats.face_points;
        else ++out_.stats.virtual_face_points;
        return chords_[key] = chord;
    }

    void triangle(std::int32_t a, std::int32_t b, std::int32_t c) {
        if (a < 0 || b < 0 || c < 0) return;
        out_.mesh.triangles.push_back(
            {std::uint32_t(a), std::uint32_t(b), std::uint32_t(c)});
    }

    // All triangles at grid edge (i, j, k, axis a) when it is cut.
    void edge(int i, int j, int k, int a) {
        const Eigen::Vector3i p(i, j, k);
        Eigen::Vector3i q = p;
        q[a] += 1;
        if (q[a] >= n_[a]) return;
        const bool low_positive = positive(i, j, k);
        if (low_positive == positive(q.x(), q.y(), q.z())) return;
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        // Ring of the four cells around the edge, counter-clockwise about +a.
        static constexpr int kRing[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        std::array<Eigen::Vector3i, 4> origin;
        std::array<bool, 4> present{};
        for (int r = 0; r < 4; ++r) {
            origin[std::size_t(r)] = p;
            origin[std::size_t(r)][b] -= kRing[r][0];
            origin[std::size_t(r)][c] -= kRing[r][1];
            present[std::size_t(r)] = is_cell(origin[std::size_t(r)]);
        }
        const std::int32_t ep = edge_point(p, a);
        const std::uint64_t key = edge_key(p, a);
        // Normals point from the positive to the negative side: +a when the
        // low end is positive.
        for (int s = 0; s < 4; ++s) {
            const int r = low_positive ? s : 3 - s;
            const int n = low_positive ? (s + 1) % 4 : (3 - s + 3) % 4;
            // Consecutive in oriented order: r then n.
            if (!present[std::size_t(r)] && !present[std::size_t(n)]) continue;
            const Eigen::Vector3i d = origin[std::size_t(n)] - origin[std::size_t(r)];
            const int x = d[b] != 0 ? b : c;
            const bool n_higher = d[x] > 0;
            if (present[std::size_t(r)] && present[std::size_t(n)]) {
                const CellInfo& ri = cell(origin[std::size_t(r)]);
                const CellInfo& ni = cell(origin[std::size_t(n)]);
                const int er = local_edge(origin[std::size_t(r)], p, a);
                const int en = local_edge(origin[std::size_t(n)], p, a);
                const std::int32_t vr = ri.edge_vertex[std::size_t(er)];
                const std::int32_t vn = ni.edge_vertex[std::size_t(en)];
                if (vr < 0 || vn < 0) continue;
                const int fr = 2 * x + (n_higher ? 1 : 0);
                const int other = segment_end(ri, er, fr);
                if (other < 0) continue;
                const Eigen::Vector3i op =
                    edge_origin(origin[std::size_t(r)], other);
                const int oa = cube::kEdgeAxis[std::size_t(other)];
                const std::int32_t oep = edge_point(op, oa);
                const Eigen::Vector3i& lo =
                    n_higher ? origin[std::size_t(r)] : origin[std::size_t(n)];
                const CellInfo& lo_info = n_higher ? ri : ni;
                const std::uint64_t okey = edge_key(op, oa);
                const bool chord = chord_split(
                    lo, x, lo_info, key, okey, n_higher ? vr : vn,
                    n_higher ? vn : vr, ep, oep);
                if (!chord) {
                    triangle(vr, vn, ep);
                } else if (key < okey) {
                    // Diamond (vr, oep, vn, ep) split along oep–ep.
                    triangle(vr, oep, ep);
                    triangle(vn, ep, oep);
                }
            } else if (present[std::size_t(r)]) {
                // r is followed by the box: its cone's rim runs along the
                // box face straight to the segment's other crossing.
                const CellInfo& ri = cell(origin[std::size_t(r)]);
                const int er = local_edge(origin[std::size_t(r)], p, a);
                const std::int32_t vr = ri.edge_vertex[std::size_t(er)];
                if (vr < 0) continue;
                const int fr = 2 * x + (n_higher ? 1 : 0);
                const int other = segment_end(ri, er, fr);
                if (other < 0) continue;
                const std::int32_t oep =
                    edge_point(edge_origin(origin[std::size_t(r)], other),
                               cube::kEdgeAxis[std::size_t(other)]);
                triangle(vr, oep, ep);
            }
        }
    }

    VolumeView view_;
    TriangulateCellsParams params_;
    Eigen::Vector3i n_;
    TriangulateCellsResult out_;
    std::vector<Eigen::Vector3d> grid_;
    std::unordered_map<std::int64_t, CellInfo> cells_;
    std::unordered_map<std::uint64_t, std::int32_t> edge_points_;
    std::map<std::pair<std::uint64_t, std::uint64_t>, bool> chords_;
    bool force_chords_ = std::getenv("ISORAY_CHORDS") != nullptr;
    bool force_dual_ = std::getenv("ISORAY_DUAL") != nullptr;
};

}  // namespace

TriangulateCellsResult triangulate_cells(const VolumeView& volume,
                                         const TriangulateCellsParams& params) {
    return Triangulator(volume, params).run();
}

}  // namespace isoray
