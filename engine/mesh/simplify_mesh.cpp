#include "engine/mesh/simplify_mesh.h"

#include <CGAL/Simple_cartesian.h>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Geometry/QuadricT.hh>
#include <OpenMesh/Tools/Decimater/CollapseInfoT.hh>
#include <OpenMesh/Tools/Utils/HeapT.hh>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/cell/surface_distance.h"
#include "engine/exceptions.h"
#include "engine/io/mesh_types.h"
#include "engine/mesh/split_quads.h"
#include "engine/mesh/triangles_intersect.h"
#include "engine/volume/padded_sampler.h"

namespace isoray {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
// Points in grid index space (voxels), double precision.
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<IsoTraits>;
using OpenMesh::FaceHandle;
using OpenMesh::VertexHandle;

Eigen::Vector3d to_eigen(const OpenMesh::Vec3d& p) { return {p[0], p[1], p[2]}; }
Kernel::Point_3 to_cgal(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// Side of a bucket of the face grid (voxels): input faces span about one.
constexpr double kBucket = 2.0;

// Faces by the buckets their bounding boxes overlap, for the crossing test.
class FaceGrid {
public:
    template <class Visit>
    void for_buckets(const Eigen::AlignedBox3d& box, const Visit& visit) {
        const Eigen::Vector3d lo = (box.min() / kBucket).array().floor();
        const Eigen::Vector3d hi = (box.max() / kBucket).array().floor();
        for (long z = long(lo.z()); z <= long(hi.z()); ++z)
            for (long y = long(lo.y()); y <= long(hi.y()); ++y)
                for (long x = long(lo.x()); x <= long(hi.x()); ++x) visit(key(x, y, z));
    }
    void insert(const Eigen::AlignedBox3d& box, std::uint32_t face) {
        for_buckets(box, [&](std::uint64_t k) { buckets_[k].push_back(face); });
    }
    void erase(const Eigen::AlignedBox3d& box, std::uint32_t face) {
        for_buckets(box, [&](std::uint64_t k) {
            auto& b = buckets_[k];
            const auto it = std::find(b.begin(), b.end(), face);
            if (it != b.end()) b.erase(it);
        });
    }
    const std::vector<std::uint32_t>* bucket(std::uint64_t k) const {
        const auto it = buckets_.find(k);
        return it == buckets_.end() ? nullptr : &it->second;
    }

private:
    // 21 bits per axis, offset so that the padding's −1 stays positive.
    static std::uint64_t key(long x, long y, long z) {
        constexpr long kOffset = 1L << 20;
        return (std::uint64_t(x + kOffset) << 42) | (std::uint64_t(y + kOffset) << 21) |
               std::uint64_t(z + kOffset);
    }
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> buckets_;
};

// What the checks of the file comment measure against.
struct ExactSurface {
    detail::PaddedSampler grid;
    std::array<long, 3> cell_lo{}, cell_hi{};
    double isovalue = 0;
    double tolerance = 0;
    double cos_max_turn = 0.5;
    std::vector<Eigen::Vector3d> reference;  // index space, per source vertex
};

// Greedy edge collapse, cheapest quadric error first, with the exact
// checks of the file comment run only on the candidate at the top of the
// heap. OpenMesh's DecimaterT runs every check on every candidate each time
// its neighbourhood changes; the exact checks cost far more than the
// quadric, and most candidates never reach the top.
class Simplifier {
public:
    // `source`: each vertex's input vertex; `moved`: set where a vertex
    // left it for a placed point.
    Simplifier(TriMesh& m, const ExactSurface& s, SimplifyMeshStats& stats,
               OpenMesh::VPropHandleT<std::uint32_t> source, OpenMesh::VPropHandleT<bool> moved)
        : m_(m), s_(s), stats_(stats), source_(source), moved_(moved) {
        m_.add_property(carried_);
        m_.add_property(quadric_);
        m_.add_property(cost_);
        m_.add_property(position_);
        for (const auto h : m_.halfedges()) m_.property(position_, h) = -1;
        heap_.getInterface() = HeapInterface{&m_, cost_, position_};
        // Each vertex's reference point is carried by its first face.
        for (const auto v : m_.vertices()) {
            for (const auto f : m_.vf_range(v)) {
                m_.property(carried_, f).push_back(m_.property(source_, v));
                break;
            }
        }
        // Garland & Heckbert's area-weighted plane quadrics.
        for (const auto v : m_.vertices()) m_.property(quadric_, v).clear();
        for (const auto f : m_.faces()) {
            const auto c = corners(f);
            Eigen::Vector3d n = (c[1] - c[0]).cross(c[2] - c[0]);
            const double twice_area = n.norm();
            if (!(twice_area > 0)) continue;
            n /= twice_area;
            OpenMesh::Geometry::Quadricd q(n.x(), n.y(), n.z(), -n.dot(c[0]));
            q *= 0.5 * twice_area;
            for (const auto v : m_.fv_range(f)) m_.property(quadric_, v) += q;
        }
        face_place_.resize(m_.n_faces());
        for (const auto f : m_.faces()) {
            if (m_.status(f).deleted()) continue;
            enter(f);
        }
        stamp_.assign(m_.n_faces(), 0);
    }

    ~Simplifier() {
        m_.remove_property(carried_);
        m_.remove_property(quadric_);
        m_.remove_property(cost_);
        m_.remove_property(position_);
    }

    // Collapses, cheapest first, until none passes.
    void run(const std::function<void(double)>& progress) {
        std::size_t removable = 0;
        for (const auto v : m_.vertices()) removable += !m_.status(v).locked();
        const std::size_t report_every = std::max<std::size_t>(1, removable / 100);
        for (const auto v : m_.vertices()) enqueue_outgoing(v);
        while (!heap_.empty()) {
            const OpenMesh::HalfedgeHandle h = heap_.front();
            heap_.pop_front();
            const CollapseInfo ci(m_, h);
            if (!topology_allows(ci)) continue;
            const std::optional<Eigen::Vector3d> placed = placement(ci);
            if (placed && exact_checks_pass(Change(ci), *placed)) {
                collapse(ci, *placed);
                ++stats_.placed_collapses;
            } else if (exact_checks_pass(Change(ci), to_eigen(ci.p1))) {
                collapse(ci, to_eigen(ci.p1));
            } else {
                continue;
            }
            if (++stats_.collapses % report_every == 0 && progress)
                progress(std::min(1.0, double(stats_.collapses) / double(removable)));
        }
    }

private:
    using CollapseInfo = OpenMesh::Decimater::CollapseInfoT<TriMesh>;

    // What the exact checks judge: v0 merged into v1, which was at p1; fl
    // and fr the faces that vanish with v0.
    struct Change {
        VertexHandle v0, v1;
        FaceHandle fl, fr;
        Eigen::Vector3d p1;
        explicit Change(const CollapseInfo& ci)
            : v0(ci.v0), v1(ci.v1), fl(ci.fl), fr(ci.fr), p1(to_eigen(ci.p1)) {}
    };

    // The heap's view of a half-edge: its collapse cost and heap position
    // as properties; ties go to the lower half-edge, so the order is total.
    struct HeapInterface {
        TriMesh* m;
        OpenMesh::HPropHandleT<double> cost;
        OpenMesh::HPropHandleT<int> position;
        bool less(OpenMesh::HalfedgeHandle a, OpenMesh::HalfedgeHandle b) const {
            const double ca = m->property(cost, a), cb = m->property(cost, b);
            return ca != cb ? ca < cb : a.idx() < b.idx();
        }
        bool greater(OpenMesh::HalfedgeHandle a, OpenMesh::HalfedgeHandle b) const {
            return less(b, a);
        }
        int get_heap_position(OpenMesh::HalfedgeHandle h) const {
            return m->property(position, h);
        }
        void set_heap_position(OpenMesh::HalfedgeHandle h, int i) { m->property(position, h) = i; }
    };

    // A face around v0 as the collapse leaves it: v0 moved onto v1.
    struct NextFace {
        std::array<VertexHandle, 3> v;
        std::array<Eigen::Vector3d, 3> p;
    };

    // Every half-edge out of v (unless v is kept) into the heap at its
    // quadric cost: the summed quadrics at the kept end.
    void enqueue_outgoing(VertexHandle v) {
        if (m_.status(v).locked() || m_.status(v).deleted()) return;
        for (const auto h : m_.voh_range(v)) {
            const VertexHandle v1 = m_.to_vertex_handle(h);
            OpenMesh::Geometry::Quadricd q = m_.property(quadric_, v);
            q += m_.property(quadric_, v1);
            m_.property(cost_, h) = q(m_.point(v1));
            if (heap_.is_stored(h))
                heap_.update(h);
            else
                heap_.insert(h);
        }
    }

    void dequeue_around(VertexHandle v) {
        for (const auto h : m_.voh_range(v))
            for (const auto g : {h, m_.opposite_halfedge_handle(h)})
                if (heap_.is_stored(g)) heap_.remove(g);
    }

    // OpenMesh's link condition and the decimater's own topological tests.
    bool topology_allows(const CollapseInfo& ci) {
        if (m_.status(ci.v0).locked() || !m_.is_collapse_ok(ci.v0v1)) return false;
        if (ci.vl.is_valid() && ci.vr.is_valid() && m_.find_halfedge(ci.vl, ci.vr).is_valid() &&
            m_.valence(ci.vl) == 3 && m_.valence(ci.vr) == 3)
            return false;
        // At least two faces around v0.
        return m_.cw_rotated_halfedge_handle(m_.cw_rotated_halfedge_handle(ci.v0v1)) != ci.v0v1;
    }

    // Where the merged vertex goes: the exact surface point (ray
    // intersection, project_to_surface) nearest the point of the edge
    // where the summed quadric is least; nothing when v1 must stay (locked)
    // or no surface point is found.
    std::optional<Eigen::Vector3d> placement(const CollapseInfo& ci) {
        if (m_.status(ci.v1).locked()) return std::nullopt;
        OpenMesh::Geometry::Quadricd q = m_.property(quadric_, ci.v0);
        q += m_.property(quadric_, ci.v1);
        Eigen::Matrix3d a;
        a << q.a(), q.b(), q.c(), q.b(), q.e(), q.f(), q.c(), q.f(), q.h();
        const Eigen::Vector3d b(q.d(), q.g(), q.i());
        const Eigen::Vector3d p0 = to_eigen(ci.p0), e = to_eigen(ci.p1) - p0;
        const double curvature = e.dot(a * e);
        const double t = curvature > 0 ? std::clamp(-e.dot(a * p0 + b) / curvature, 0.0, 1.0)
                                       : 0.5;
        if (t == 1.0) return std::nullopt;  // the half-edge collapse itself
        return project_to_surface(s_.grid, s_.cell_lo, s_.cell_hi, s_.isovalue, p0 + t * e,
                                  e.norm());
    }

    // Checks 1–4 of the file comment for merging v0 into v1 at `target`.
    bool exact_checks_pass(const Change& ci, const Eigen::Vector3d& target) {
        const bool moved = target != ci.p1;
        gather(ci, target, moved);
        // 4: no turn, no degenerate face.
        for (std::size_t i = 0; i < next_.size(); ++i) {
            const auto& t = next_[i];
            const Eigen::Vector3d n_new = (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]);
            const Eigen::Vector3d& n_old = normal_before_[i];
            const double a = n_new.norm(), b = n_old.norm();
            if (!(a > 1e-12 * (t.p[1] - t.p[0]).squaredNorm()) ||
                !(n_new.dot(n_old) >= s_.cos_max_turn * a * b))
                return refuse(stats_.refused_normal);
        }
        // 1: every point the faces around v0 (and v1, when it moves) carried,
        // and their own, near a face around the merged vertex.
        tris_.clear();
        for (const auto& t : next_)
            tris_.emplace_back(to_cgal(t.p[0]), to_cgal(t.p[1]), to_cgal(t.p[2]));
        if (!moved)
            for (const auto f : m_.vf_range(ci.v1)) {
                if (f == ci.fl || f == ci.fr) continue;
                const auto c = corners(f);
                tris_.emplace_back(to_cgal(c[0]), to_cgal(c[1]), to_cgal(c[2]));
            }
        const double bound2 = s_.tolerance * s_.tolerance;
        // Tried first: the face that replaces the point's carrier, which
        // the point is usually near.
        const auto near_faces = [&](std::uint32_t point, std::size_t first) {
            const Kernel::Point_3 q = to_cgal(s_.reference[point]);
            if (CGAL::squared_distance(q, tris_[first]) <= bound2) return true;
            for (const auto& t : tris_)
                if (CGAL::squared_distance(q, t) <= bound2) return true;
            return false;
        };
        std::size_t replacement = 0;  // next_ index of the ring's next face
        const auto ring_near_faces = [&](VertexHandle v) {
            if (!near_faces(m_.property(source_, v), replacement)) return false;
            for (const auto f : m_.vf_range(v)) {
                const bool gone = f == ci.fl || f == ci.fr;
                const std::size_t first = gone ? 0 : replacement++;
                for (const std::uint32_t q : m_.property(carried_, f))
                    if (!near_faces(q, first)) return false;
            }
            return true;
        };
        if (tris_.empty() || !ring_near_faces(ci.v0) || (moved && !ring_near_faces(ci.v1)))
            return refuse(stats_.refused_surface_to_mesh);
        // 2: every new face near the surface.
        for (const auto& t : next_)
            if (!triangle_near_surface(s_.grid, s_.cell_lo, s_.cell_hi, s_.isovalue, t.p[0],
                                       t.p[1], t.p[2], s_.tolerance))
                return refuse(stats_.refused_mesh_to_surface);
        // 3: no new face crosses another.
        for (std::size_t i = 0; i < next_.size(); ++i)
            if (crosses(ci, moved, i)) return refuse(stats_.refused_crossing);
        return true;
    }

    // Merges v0 into v1 at `target`: the points the changed faces carried
    // go to the nearest face around the merged vertex; its neighbourhood
    // is asked again.
    void collapse(const CollapseInfo& ci, const Eigen::Vector3d& target) {
        const bool moved = target != to_eigen(ci.p1);
        pending_.clear();
        const auto take_ring = [&](VertexHandle v, bool points) {
            if (points) pending_.push_back(m_.property(source_, v));
            for (const auto f : m_.vf_range(v)) {
                if (points) {
                    auto& c = m_.property(carried_, f);
                    pending_.insert(pending_.end(), c.begin(), c.end());
                    c.clear();
                }
                leave(f);
            }
        };
        take_ring(ci.v0, true);
        // v1's faces leave the grid too (fl and fr are among v0's).
        for (const auto f : m_.vf_range(ci.v1))
            if (f != ci.fl && f != ci.fr) {
                if (moved) {
                    auto& c = m_.property(carried_, f);
                    pending_.insert(pending_.end(), c.begin(), c.end());
                    c.clear();
                }
                leave(f);
            }
        if (moved) pending_.push_back(m_.property(source_, ci.v1));
        m_.property(quadric_, ci.v1) += m_.property(quadric_, ci.v0);
        dequeue_around(ci.v0);
        dequeue_around(ci.v1);
        m_.collapse(ci.v0v1);
        if (moved) {
            m_.set_point(ci.v1, {target.x(), target.y(), target.z()});
            m_.property(moved_, ci.v1) = true;
        }
        settle(ci.v1);
        // Every vertex whose faces changed: v1 and its ring.
        enqueue_outgoing(ci.v1);
        for (const auto v : m_.vv_range(ci.v1)) enqueue_outgoing(v);
    }

    // After v's faces changed: they go back into the crossing grid, and
    // the points in pending_ to the nearest of them.
    void settle(VertexHandle v) {
        tris_.clear();
        faces_.clear();
        for (const auto f : m_.vf_range(v)) {
            enter(f);
            const auto c = corners(f);
            tris_.emplace_back(to_cgal(c[0]), to_cgal(c[1]), to_cgal(c[2]));
            faces_.push_back(f);
        }
        for (const std::uint32_t q : pending_) {
            const Kernel::Point_3 p = to_cgal(s_.reference[q]);
            std::size_t best = 0;
            double best_d2 = std::numeric_limits<double>::infinity();
            for (std::size_t i = 0; i < tris_.size(); ++i) {
                const double d2 = CGAL::squared_distance(p, tris_[i]);
                if (d2 < best_d2) best_d2 = d2, best = i;
            }
            m_.property(carried_, faces_[best]).push_back(q);
        }
    }

    bool refuse(std::size_t& count) {
        ++count;
        return false;
    }

    std::array<Eigen::Vector3d, 3> corners(FaceHandle f) const {
        std::array<Eigen::Vector3d, 3> c;
        int i = 0;
        for (const auto v : m_.fv_range(f)) c[std::size_t(i++)] = to_eigen(m_.point(v));
        return c;
    }

    // A face into the crossing grid, its box and corners kept beside it so
    // that the crossing test reads no mesh connectivity; and out again.
    void enter(FaceHandle f) {
        FacePlace& place = face_place_[std::size_t(f.idx())];
        int i = 0;
        place.box.setEmpty();
        for (const auto v : m_.fv_range(f)) {
            place.v[std::size_t(i++)] = v;
            place.box.extend(to_eigen(m_.point(v)));
        }
        grid_.insert(place.box, std::uint32_t(f.idx()));
    }
    void leave(FaceHandle f) {
        grid_.erase(face_place_[std::size_t(f.idx())].box, std::uint32_t(f.idx()));
    }

    // next_: the faces around v0 but fl and fr with v0 merged into v1 at
    // `target`, and when v1 moves, the faces around v1 too.
    void gather(const Change& ci, const Eigen::Vector3d& target, bool moved) {
        next_.clear();
        normal_before_.clear();
        const auto add_ring = [&](VertexHandle centre) {
            for (const auto f : m_.vf_range(centre)) {
                if (f == ci.fl || f == ci.fr) continue;
                NextFace t;
                int i = 0;
                std::array<Eigen::Vector3d, 3> before;
                for (const auto v : m_.fv_range(f)) {
                    const auto k = std::size_t(i++);
                    before[k] = to_eigen(m_.point(v));
                    t.v[k] = v == ci.v0 ? ci.v1 : v;
                    t.p[k] = t.v[k] == ci.v1 ? target : before[k];
                }
                next_.push_back(t);
                normal_before_.push_back((before[1] - before[0]).cross(before[2] - before[0]));
            }
        };
        add_ring(ci.v0);
        if (moved) add_ring(ci.v1);
    }

    // Whether new face i crosses another of next_ or any face that stays
    // (one around neither v0 nor, when it moves, v1).
    bool crosses(const Change& ci, bool moved, std::size_t i) {
        const NextFace& t = next_[i];
        const auto shared_with = [&](const std::array<VertexHandle, 3>& other) {
            std::array<int, 3> shared{-1, -1, -1};
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b)
                    if (t.v[std::size_t(a)] == other[std::size_t(b)]) shared[std::size_t(a)] = b;
            return shared;
        };
        for (std::size_t j = i + 1; j < next_.size(); ++j)
            if (triangles_intersect(t.p, next_[j].p, shared_with(next_[j].v))) return true;
        Eigen::AlignedBox3d b;
        for (const auto& p : t.p) b.extend(p);
        ++epoch_;
        bool hit = false;
        grid_.for_buckets(b, [&](std::uint64_t k) {
            if (hit) return;
            const auto* bucket = grid_.bucket(k);
            if (!bucket) return;
            for (const std::uint32_t g : *bucket) {
                if (stamp_[g] == epoch_) continue;
                stamp_[g] = epoch_;
                const FacePlace& place = face_place_[g];
                if (!place.box.intersects(b)) continue;
                const auto& gv = place.v;
                if (std::find(gv.begin(), gv.end(), ci.v0) != gv.end() ||
                    (moved && std::find(gv.begin(), gv.end(), ci.v1) != gv.end()))
                    continue;  // replaced by next_
                const std::array<Eigen::Vector3d, 3> gp{to_eigen(m_.point(gv[0])),
                                                        to_eigen(m_.point(gv[1])),
                                                        to_eigen(m_.point(gv[2]))};
                if (triangles_intersect(t.p, gp, shared_with(gv))) {
                    hit = true;
                    return;
                }
            }
        });
        return hit;
    }

    TriMesh& m_;
    const ExactSurface& s_;
    SimplifyMeshStats& stats_;
    OpenMesh::VPropHandleT<std::uint32_t> source_;
    OpenMesh::VPropHandleT<bool> moved_;
    OpenMesh::FPropHandleT<std::vector<std::uint32_t>> carried_;
    OpenMesh::VPropHandleT<OpenMesh::Geometry::Quadricd> quadric_;
    OpenMesh::HPropHandleT<double> cost_;
    OpenMesh::HPropHandleT<int> position_;
    OpenMesh::Utils::HeapT<OpenMesh::HalfedgeHandle, HeapInterface> heap_;
    struct FacePlace {
        Eigen::AlignedBox3d box;
        std::array<VertexHandle, 3> v;
    };
    FaceGrid grid_;
    std::vector<FacePlace> face_place_;  // by face index, while in grid_
    std::vector<std::uint32_t> stamp_;
    std::uint32_t epoch_ = 0;
    std::vector<NextFace> next_;
    std::vector<Eigen::Vector3d> normal_before_;
    std::vector<Kernel::Triangle_3> tris_;
    std::vector<FaceHandle> faces_, ring_;
    std::vector<std::uint32_t> pending_;
};

}  // namespace

SimplifyMeshResult simplify_mesh(const VolumeView& volume, const IndexedMesh& input,
                                 const SimplifyMeshParams& params) {
    const auto start = std::chrono::steady_clock::now();
    if (!std::isfinite(params.tolerance) || params.tolerance < 0)
        throw InvalidInput("simplify: the tolerance must be a finite number ≥ 0, not " +
                           std::to_string(params.tolerance));
    IndexedMesh mesh = input;
    for (const auto& t : mesh.triangles)
        for (const auto v : t)
            if (v >= mesh.points_world.size())
                throw InvalidInput("simplify: a face names vertex " + std::to_string(v) +
                                   " of " + std::to_string(mesh.points_world.size()));
    for (const auto& q : mesh.quads)
        for (const auto v : q)
            if (v >= mesh.points_world.size())
                throw InvalidInput("simplify: a face names vertex " + std::to_string(v) +
                                   " of " + std::to_string(mesh.points_world.size()));
    split_quads(mesh, ExecutionPolicy::Sequential);
    SimplifyMeshResult result;
    result.stats.input_triangles = mesh.triangles.size();

    ExactSurface surface;
    const auto& d = volume.dims();
    surface.grid = {.view = volume, .nx = d.x(), .ny = d.y(), .nz = d.z(),
                    .padded = params.close_boundary,
                    .outside = params.close_boundary && volume.sample_count() > 0
                                   ? value_range(volume).min
                                   : 0.0};
    const long pad = params.close_boundary ? 1 : 0;
    surface.cell_lo = {-pad, -pad, -pad};
    surface.cell_hi = {long(d.x()) - 1 + pad, long(d.y()) - 1 + pad, long(d.z()) - 1 + pad};
    surface.isovalue = params.isovalue;
    surface.tolerance = params.tolerance;
    surface.cos_max_turn = std::cos(params.max_normal_turn_degrees * std::numbers::pi / 180.0);
    const auto& g = volume.geometry;
    surface.reference.reserve(mesh.points_world.size());
    for (const auto& p : mesh.points_world)
        surface.reference.push_back((p - g.origin_world).cwiseQuotient(g.spacing_world));

    TriMesh m;
    m.request_vertex_status();
    m.request_edge_status();
    m.request_halfedge_status();
    m.request_face_status();
    OpenMesh::VPropHandleT<std::uint32_t> source;
    OpenMesh::VPropHandleT<bool> moved;
    m.add_property(source);
    m.add_property(moved);
    const auto add_vertex = [&](std::uint32_t i) {
        const Eigen::Vector3d& p = surface.reference[i];
        const VertexHandle v = m.add_vertex({p.x(), p.y(), p.z()});
        m.property(source, v) = i;
        m.property(moved, v) = false;
        return v;
    };
    std::vector<VertexHandle> handle(mesh.points_world.size());
    for (std::uint32_t i = 0; i < handle.size(); ++i) handle[i] = add_vertex(i);
    std::vector<VertexHandle> locked;
    for (const auto& t : mesh.triangles) {
        const std::array<VertexHandle, 3> v{handle[t[0]], handle[t[1]], handle[t[2]]};
        if (m.add_face(v[0], v[1], v[2]).is_valid()) continue;
        ++result.stats.faces_split_off;
        const std::array<VertexHandle, 3> copy{add_vertex(t[0]), add_vertex(t[1]),
                                               add_vertex(t[2])};
        m.add_face(copy[0], copy[1], copy[2]);
        locked.insert(locked.end(), v.begin(), v.end());
        locked.insert(locked.end(), copy.begin(), copy.end());
    }
    for (const auto v : locked) m.status(v).set_locked(true);
    for (const auto v : m.vertices())
        if (m.is_boundary(v)) m.status(v).set_locked(true);

    if (params.tolerance > 0 && m.n_faces() > 0) {
        Simplifier simplifier(m, surface, result.stats, source, moved);
        simplifier.run(params.progress);
    }

    // Output: the surviving vertices in the order of their input vertices,
    // at the input's coordinates unless placed anew.
    std::vector<VertexHandle> survivor(mesh.points_world.size());
    for (const auto v : m.vertices())
        if (!m.status(v).deleted()) survivor[m.property(source, v)] = v;
    std::vector<std::uint32_t> out_index(mesh.points_world.size(), 0);
    for (std::size_t i = 0; i < survivor.size(); ++i) {
        const VertexHandle v = survivor[i];
        if (!v.is_valid()) continue;
        out_index[i] = std::uint32_t(result.mesh.points_world.size());
        result.mesh.points_world.push_back(
            m.property(moved, v) ? volume.to_world(to_eigen(m.point(v))) : mesh.points_world[i]);
    }
    for (const auto f : m.faces()) {
        if (m.status(f).deleted()) continue;
        std::array<std::uint32_t, 3> t{};
        int i = 0;
        for (const auto v : m.fv_range(f)) t[std::size_t(i++)] = out_index[m.property(source, v)];
        result.mesh.triangles.push_back(t);
    }
    result.stats.triangles = result.mesh.triangles.size();
    result.stats.vertices = result.mesh.points_world.size();
    result.stats.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

}  // namespace isoray
