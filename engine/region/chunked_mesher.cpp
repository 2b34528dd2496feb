#include "engine/region/chunked_mesher.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <iterator>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <tuple>

#include "engine/region/detail/brick_fine.h"
#include "engine/region/mesh_adaptive_region.h"
#include "octree/parallel.h"

namespace isoray {
namespace {

// Cells within this distance of a changed sample may own a face that
// changes: a sample's cells are one below it and its own, their faces are
// owned up to one cell above, and a welded tie vertex can move a face's
// vertex to a neighbouring cell's.
constexpr int kReach = 2;

bool same_mesh(const RegionMesh& a, const RegionMesh& b) {
    return a.vertex_key == b.vertex_key && a.mesh.points_world == b.mesh.points_world &&
           a.mesh.triangles == b.mesh.triangles && a.mesh.quads == b.mesh.quads;
}

// Bricks handed to one task: a brick's mesh is a whole mesher run.
constexpr std::size_t kBrickGrain = 1;

}  // namespace

struct ChunkedMesher::Kept {
    std::vector<detail::BrickFine> bricks;  // fine meshes
    std::vector<std::uint64_t> used;  // per brick: the tick of its last use
    std::vector<std::size_t> held;    // per brick: its bytes when last counted
    std::uint64_t tick = 0;
    std::size_t bytes = 0;  // the sum of held
    void recount(std::size_t b) {
        bytes -= held[b];
        held[b] = detail::held_bytes(bricks[b]);
        bytes += held[b];
    }
    void drop(std::size_t b) {
        bricks[b] = {};
        recount(b);
    }
    // A typical job's wall time (ms) by kind, for deadlines: running mean
    // and variance; a job is started when its mean plus two deviations
    // fits (about 19 in 20 then do, for a bell-shaped spread).
    struct JobCost {
        double mean = 0, variance = 0;
        bool known = false;
        double estimate() const { return mean + 2 * std::sqrt(variance); }
        void learn(const std::vector<double>& ms) {
            constexpr double kWeight = 0.1;  // of each new job
            for (const double x : ms) {
                if (!known) {
                    mean = x;
                    known = true;
                    continue;
                }
                const double d = x - mean;
                mean += kWeight * d;
                variance = (1 - kWeight) * (variance + kWeight * d * d);
            }
        }
    };
    JobCost decide_cost, mesh_cost;
};

ChunkedMesher::~ChunkedMesher() = default;

void ChunkedMesher::trim_fine_cache() const {
    Kept& c = *kept_;
    if (c.bytes <= params_.fine_cache_bytes) return;
    std::vector<std::size_t> order;
    for (std::size_t b = 0; b < c.bricks.size(); ++b)
        if (c.held[b] > 0) order.push_back(b);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return std::tie(c.used[a], a) < std::tie(c.used[b], b);
    });
    for (std::size_t i = 0; i < order.size() && c.bytes > params_.fine_cache_bytes; ++i)
        c.drop(order[i]);
}

ChunkedMesher::ChunkedMesher(const SampleSource& source,
                             const ChunkedMesherParams& params)
    : source_(source), params_(params) {
    if (params_.adaptive) {
        detail::check_brick_size(*params_.adaptive);
        params_.brick = params_.adaptive->brick;
        params_.mesh.isovalue = params_.adaptive->adaptive.isovalue;
        params_.mesh.close_boundary = params_.adaptive->adaptive.close_boundary;
        params_.mesh.policy = params_.adaptive->adaptive.policy;
    }
    if (params_.brick < 1)
        throw InvalidInput("chunked mesher: bricks need at least one cell per edge");
    if (!std::isfinite(params_.mesh.isovalue))
        throw InvalidInput("chunked mesher: isovalue must be finite");
    const VolumeGeometry& g = source.geometry();
    if (g.dims.minCoeff() < 2)
        throw InvalidInput("chunked mesher: every dimension needs at least 2 samples");
    grid_ = cell_grid(g, params_.mesh.close_boundary);
    const Eigen::Vector3i cells = grid_.hi - grid_.lo;
    count_ = (cells.array() + params_.brick - 1) / params_.brick;
    for (int z = 0; z < count_.z(); ++z)
        for (int y = 0; y < count_.y(); ++y)
            for (int x = 0; x < count_.x(); ++x) {
                const Eigen::Vector3i lo =
                    grid_.lo + params_.brick * Eigen::Vector3i(x, y, z);
                boxes_.push_back(
                    {lo, (lo.array() + params_.brick).min(grid_.hi.array())});
            }
    ranges_.resize(boxes_.size());
    parallel_for(params_.mesh.policy, boxes_.size(), kBrickGrain,
                 [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) ranges_[i] = read_range(i);
    });
    padding_ = std::numeric_limits<double>::infinity();
    for (const ValueRange& r : ranges_) padding_ = std::min(padding_, r.min);
    meshes_.resize(boxes_.size());
    std::vector<std::size_t> all(boxes_.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    stats_.bricks = boxes_.size();
    if (params_.adaptive) {
        leaves_.resize(boxes_.size());
        kept_ = std::make_unique<Kept>();
        kept_->bricks.resize(boxes_.size());
        kept_->used.assign(boxes_.size(), 0);
        kept_->held.assign(boxes_.size(), 0);
        StagedUpdate u = stage(all, all, params_.adaptive->brick_tolerance);
        advance(u, 0);
        commit(std::move(u));
    } else {
        remesh(all);
    }
}

std::size_t ChunkedMesher::index(const Eigen::Vector3i& b) const {
    return (std::size_t(b.z()) * std::size_t(count_.y()) + std::size_t(b.y())) *
               std::size_t(count_.x()) +
           std::size_t(b.x());
}

// The samples of brick b's cells that are in the grid (not the padding).
ValueRange ChunkedMesher::read_range(std::size_t b) const {
    const Eigen::Vector3i dims = source_.geometry().dims;
    const Eigen::Vector3i lo = boxes_[b].lo.cwiseMax(0);
    const Eigen::Vector3i hi = (boxes_[b].hi.array() + 1).min(dims.array());  // exclusive
    const Volume v = read_box(source_, {lo, hi - lo});
    return value_range(v.view());
}

bool ChunkedMesher::may_hold_surface(std::size_t b) const {
    // The copy mesh_region meshes (the brick and its halo) lies within the
    // samples of the brick and its neighbours, and the padding.
    ValueRange r{std::numeric_limits<double>::infinity(),
                 -std::numeric_limits<double>::infinity()};
    for_each_neighbour(b, [&](std::size_t n) {
        r.min = std::min(r.min, ranges_[n].min);
        r.max = std::max(r.max, ranges_[n].max);
    });
    if (params_.mesh.close_boundary) r.min = std::min(r.min, padding_);
    const double iso = params_.mesh.isovalue;
    return r.min < iso && r.max >= iso;  // both signs (value ≥ iso is positive)
}

void ChunkedMesher::remesh(const std::vector<std::size_t>& bricks) {
    DualContourParams p = params_.mesh;
    p.policy = ExecutionPolicy::Sequential;
    std::atomic<std::size_t> skipped{0};
    parallel_for(params_.mesh.policy, bricks.size(), kBrickGrain,
                 [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            const std::size_t k = bricks[i];
            if (!may_hold_surface(k)) {
                meshes_[k] = RegionMesh();
                skipped.fetch_add(1, std::memory_order_relaxed);
                continue;
            }
            meshes_[k] = mesh_region(source_, boxes_[k], p, padding_);
        }
    });
    stats_.skipped = skipped.load();
    stats_.meshed = bricks.size() - stats_.skipped;
}

ChunkUpdate ChunkedMesher::update(const SampleBox& changed) {
    ChunkUpdate u;
    const Eigen::Vector3i dims = source_.geometry().dims;
    const Eigen::Vector3i lo = changed.lo.cwiseMax(0);
    const Eigen::Vector3i hi = (changed.lo + changed.dims).cwiseMin(dims);  // exclusive
    if ((hi.array() <= lo.array()).any()) return u;
    ++generation_;  // a staged update read the old samples
    // Ranges of the bricks holding a changed sample (brick cells c hold
    // samples c..c+1).
    const double old_padding = padding_;
    for (std::size_t b = 0; b < boxes_.size(); ++b) {
        const CellBox& x = boxes_[b];
        if (((x.lo.array() <= hi.array() - 1) && (x.hi.array() >= lo.array())).all())
            ranges_[b] = read_range(b);
    }
    padding_ = std::numeric_limits<double>::infinity();
    for (const ValueRange& r : ranges_) padding_ = std::min(padding_, r.min);
    const bool padding_changed = params_.mesh.close_boundary && padding_ != old_padding;
    if (params_.adaptive) {
        // A brick's leaves and mesh are functions of its copy's samples
        // (and the leaves of the bricks around it): the copies holding a
        // cell of a changed sample, or the padding when it changed.
        const CellBox touched{lo.array() - 1, hi};
        std::vector<std::size_t> again;
        for (std::size_t b = 0; b < boxes_.size(); ++b) {
            const CellBox c = copy_box(b);
            const bool near_edit =
                ((c.lo.array() < touched.hi.array()) && (c.hi.array() > touched.lo.array())).all();
            const bool near_padding =
                padding_changed && ((c.lo.array() == grid_.lo.array()).any() ||
                                    (c.hi.array() == grid_.hi.array()).any());
            if (near_edit || near_padding) again.push_back(b);
        }
        // What their samples gave, and the meshes made of their leaves.
        for (const std::size_t b : again) {
            kept_->drop(b);
            for_each_neighbour(b, [&](std::size_t n) {
                kept_->bricks[n].meshed.clear();
                kept_->recount(n);
            });
        }
        StagedUpdate staged =
            stage(again, again, params_.adaptive->brick_tolerance,
                  padding_changed ? std::nullopt
                                  : std::optional(CellBox{lo.array() - 1 - kReach,
                                                          hi.array() + kReach}));
        advance(staged, 0);
        return commit(std::move(staged));
    }
    // Owner cells that can change: within kReach of a changed sample's cells.
    const CellBox reach{lo.array() - 1 - kReach, hi.array() + kReach};
    for (std::size_t b = 0; b < boxes_.size(); ++b) {
        const CellBox& x = boxes_[b];
        const bool near_edit =
            ((x.lo.array() < reach.hi.array()) && (x.hi.array() > reach.lo.array())).all();
        const bool near_padding =
            padding_changed && ((x.lo.array() <= grid_.lo.array() + kReach).any() ||
                                (x.hi.array() >= grid_.hi.array() - kReach).any());
        if (near_edit || near_padding) u.remeshed.push_back(b);
    }
    std::vector<RegionMesh> before(u.remeshed.size());
    for (std::size_t i = 0; i < u.remeshed.size(); ++i)
        before[i] = std::move(meshes_[u.remeshed[i]]);
    remesh(u.remeshed);
    for (std::size_t i = 0; i < u.remeshed.size(); ++i)
        if (!same_mesh(before[i], meshes_[u.remeshed[i]])) u.changed.push_back(u.remeshed[i]);
    return u;
}

CellBox ChunkedMesher::copy_box(std::size_t b) const {
    return brick_copy_cells(grid_, boxes_[b]);
}

double ChunkedMesher::tolerance(std::size_t b,
                                const std::function<double(const CellBox&)>& field) const {
    return field ? field(boxes_[b]) : params_.adaptive->adaptive.tolerance;
}

StagedUpdate ChunkedMesher::stage(std::vector<std::size_t> decide, std::vector<std::size_t> mesh,
                                  std::function<double(const CellBox&)> field,
                                  std::optional<CellBox> edit_reach) const {
    StagedUpdate u;
    u.edit_reach_ = edit_reach;
    u.owner_ = this;
    u.generation_ = generation_;
    u.field_ = std::move(field);
    u.fresh_.resize(decide.size());
    u.fresh_of_.assign(boxes_.size(), -1);
    for (std::size_t i = 0; i < decide.size(); ++i) u.fresh_of_[decide[i]] = std::ptrdiff_t(i);
    u.decide_ = std::move(decide);
    u.mesh_ = std::move(mesh);
    if (u.decide_.empty()) plan(u);
    return u;
}

void ChunkedMesher::check_staged(const StagedUpdate& u) const {
    if (u.owner_ != this)
        throw std::logic_error("chunked mesher: a staged update of another mesher");
    if (u.generation_ != generation_)
        throw std::logic_error("chunked mesher: a staged update from before the mesher's "
                               "last change (stage it again)");
}

void ChunkedMesher::plan(StagedUpdate& u) const {
    std::vector<std::size_t>& mesh = u.mesh_;
    const auto leaves_now = [&](std::size_t b) -> const std::vector<BrickLeaf>& {
        return u.fresh_of_[b] >= 0 ? u.fresh_[std::size_t(u.fresh_of_[b])].leaves
                                   : leaves_[b].leaves;
    };
    if (u.edit_reach_) {
        // A brick whose copy holds no coarse leaf is meshed as the uniform
        // mesher meshes it (collapse_region): from its own cells and one
        // around them, so an edit beyond the uniform reach leaves it as it
        // was. (Leaves that changed in its copy add it again below.)
        const CellBox& reach = *u.edit_reach_;
        std::erase_if(mesh, [&](std::size_t b) {
            const CellBox& x = boxes_[b];
            if (((x.lo.array() < reach.hi.array()) && (x.hi.array() > reach.lo.array())).all())
                return false;
            const CellBox c = copy_box(b);
            bool coarse = false;
            for_each_neighbour(b, [&](std::size_t n) {
                for (const BrickLeaf& l : leaves_now(n))
                    coarse = coarse || ((l.lo.array() >= c.lo.array()).all() &&
                                        (l.lo.array() + l.size <= c.hi.array()).all());
            });
            return !coarse;
        });
    }
    const auto before = [](const BrickLeaf& a, const BrickLeaf& b) {
        return std::tie(a.lo.z(), a.lo.y(), a.lo.x(), a.size) <
               std::tie(b.lo.z(), b.lo.y(), b.lo.x(), b.size);
    };
    for (std::size_t i = 0; i < u.decide_.size(); ++i) {
        const std::size_t k = u.decide_[i];
        const std::vector<BrickLeaf>& now = u.fresh_[i].leaves;
        const std::vector<BrickLeaf>& was = leaves_[k].leaves;
        if (now == was) continue;
        ++u.leaves_changed_;
        // The leaves in one list and not the other reach the copies of the
        // bricks around that hold them (collapse_region reads only the
        // leaves inside its copy).
        std::vector<BrickLeaf> differ;
        std::set_symmetric_difference(now.begin(), now.end(), was.begin(), was.end(),
                                      std::back_inserter(differ), before);
        // Same cells, another vertex: in neither difference.
        for (const BrickLeaf& a : now) {
            const auto it = std::lower_bound(was.begin(), was.end(), a, before);
            if (it != was.end() && !before(a, *it) && !(*it == a)) differ.push_back(a);
        }
        for_each_neighbour(k, [&](std::size_t n) {
            const CellBox c = copy_box(n);
            for (const BrickLeaf& l : differ)
                if (c.contains(l.lo)) {
                    mesh.push_back(n);
                    return;
                }
        });
    }
    std::sort(mesh.begin(), mesh.end());
    mesh.erase(std::unique(mesh.begin(), mesh.end()), mesh.end());
    u.meshes_.resize(mesh.size());
    u.skipped_.assign(mesh.size(), 0);
    u.planned_ = true;
}

namespace {

using Clock = std::chrono::steady_clock;

// Runs jobs `first`.. `first + n − 1` (job(i) for each) on the threads
// available, each worker claiming the next in order: while fewer than
// `limit` are claimed and, with a deadline, while the time left exceeds
// estimate(i) (ms) of the next job i — except that the call's first claim
// is free when `free`. The claimed jobs all run, so they are a prefix.
// Returns how many ran. job(i) says whether its time is typical of job i
// (not a first run that computed the fine meshes), and then its
// milliseconds go to measured(i, ms).
template <class Job, class Estimate, class Measured>
std::size_t run_claimed(ExecutionPolicy policy, std::size_t first, std::size_t n,
                        std::size_t limit, const std::optional<Clock::time_point>& deadline,
                        const Estimate& estimate, bool free, const Job& job,
                        const Measured& measured) {
    const std::size_t end = first + std::min(n, limit);
    std::atomic<std::size_t> next{first};
    std::atomic<bool> first_free{free};
    const auto worker = [&] {
        for (;;) {
            bool take = true;
            if (deadline) {
                const std::size_t i = next.load();
                if (i >= end) return;
                const double left =
                    std::chrono::duration<double, std::milli>(*deadline - Clock::now()).count();
                take = left > estimate(i);
            }
            if (!take && !first_free.exchange(false)) return;
            first_free.store(false);
            const std::size_t i = next.fetch_add(1);
            if (i >= end) return;
            const auto t = Clock::now();
            const bool typical = job(i);
            if (typical)
                measured(i, std::chrono::duration<double, std::milli>(Clock::now() - t).count());
        }
    };
    const std::size_t workers =
        policy == ExecutionPolicy::Parallel
            ? std::min(end - first, std::size_t(std::max(1, available_threads())))
            : 1;
    parallel_for(policy, workers, 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t w = b; w < e; ++w) worker();
    });
    return std::min(next.load(), end) - first;
}

// The typical jobs' times of one call, gathered for JobCost::learn.
struct JobTimes {
    std::mutex mutex;
    std::vector<double> ms;
    void add(double t) {
        const std::lock_guard lock(mutex);
        ms.push_back(t);
    }
};

}  // namespace

std::size_t ChunkedMesher::advance(StagedUpdate& u, std::size_t jobs) const {
    return advance_impl(u, jobs == 0 ? std::numeric_limits<std::size_t>::max() : jobs,
                        std::nullopt);
}

std::size_t ChunkedMesher::advance_until(StagedUpdate& u, Clock::time_point deadline) const {
    return advance_impl(u, std::numeric_limits<std::size_t>::max(), deadline);
}

std::size_t ChunkedMesher::advance_impl(StagedUpdate& u, std::size_t jobs,
                                        std::optional<Clock::time_point> deadline) const {
    check_staged(u);
    AdaptiveRegionParams inner = *params_.adaptive;
    inner.brick_tolerance = u.field_;
    inner.adaptive.policy = ExecutionPolicy::Sequential;  // parallel over bricks
    const ExecutionPolicy outer = params_.adaptive->adaptive.policy;
    Kept& kept = *kept_;
    std::size_t ran = 0;
    // Each job touches only its own brick's kept meshes; the budget is
    // kept after the jobs.
    const bool keep = params_.fine_cache_bytes > 0;
    std::atomic<std::size_t> reused{0};
    const auto used = [&](const std::vector<std::size_t>& bricks, std::size_t first,
                          std::size_t n) {
        if (!keep) return;
        ++kept.tick;
        for (std::size_t i = first; i < first + n; ++i) {
            kept.used[bricks[i]] = kept.tick;
            kept.recount(bricks[i]);
        }
        trim_fine_cache();
        u.fine_reused_ += reused.exchange(0);
    };
    if (u.decided_ < u.decide_.size()) {
        const std::size_t first = u.decided_;
        const auto estimate = [&](std::size_t) { return kept.decide_cost.estimate(); };
        JobTimes times;
        const auto measured = [&](std::size_t, double ms) { times.add(ms); };
        const std::size_t n = run_claimed(
            outer, first, u.decide_.size() - first, jobs, deadline, estimate, true,
            [&](std::size_t i) {
                const std::size_t k = u.decide_[i];
                if (!may_hold_surface(k)) {
                    u.fresh_[i].stats.skipped = true;
                    u.fresh_[i].stats.tolerance = tolerance(k, u.field_);
                    return true;
                }
                detail::BrickFine* f = keep ? &kept.bricks[k] : nullptr;
                if (f != nullptr) {
                    const double t = tolerance(k, u.field_);
                    for (const BrickLeaves& d : f->decided)
                        if (d.stats.tolerance == t) {
                            u.fresh_[i] = d;
                            reused.fetch_add(1, std::memory_order_relaxed);
                            return false;  // a look-up, not a decide
                        }
                }
                const bool warm = f == nullptr || f->leaves.has_value();
                if (f != nullptr && f->leaves) reused.fetch_add(1, std::memory_order_relaxed);
                u.fresh_[i] = detail::decide_brick_leaves(source_, boxes_[k], inner, padding_, f);
                if (f != nullptr) f->decided.push_back(u.fresh_[i]);
                return warm;
            },
            measured);
        kept.decide_cost.learn(times.ms);
        used(u.decide_, first, n);
        u.decided_ += n;
        ran += n;
        if (u.decided_ == u.decide_.size()) plan(u);
    }
    if (!u.planned_ || ran == jobs || u.meshed_ == u.mesh_.size()) return ran;
    const std::size_t first = u.meshed_;
    const auto leaves_of = [&](std::size_t b) -> const std::vector<BrickLeaf>& {
        return u.fresh_of_[b] >= 0 ? u.fresh_[std::size_t(u.fresh_of_[b])].leaves
                                   : leaves_[b].leaves;
    };
    const auto estimate = [&](std::size_t) { return kept.mesh_cost.estimate(); };
    JobTimes times;
    const auto measured = [&](std::size_t, double ms) { times.add(ms); };
    const std::size_t n = run_claimed(
        outer, first, u.mesh_.size() - first, jobs - ran, deadline, estimate, ran == 0,
        [&](std::size_t i) {
            const std::size_t k = u.mesh_[i];
            if (!may_hold_surface(k)) {
                u.skipped_[i] = 1;
                return true;
            }
            detail::BrickFine* f = keep ? &kept.bricks[k] : nullptr;
            detail::BrickFine::Around around;
            around.fill(-1);
            if (f != nullptr) {
                const Eigen::Vector3i at = (boxes_[k].lo - grid_.lo) / params_.brick;
                for_each_neighbour(k, [&](std::size_t nb) {
                    const Eigen::Vector3i d =
                        (boxes_[nb].lo - grid_.lo) / params_.brick - at + Eigen::Vector3i::Ones();
                    around[std::size_t((d.z() * 3 + d.y()) * 3 + d.x())] =
                        u.fresh_of_[nb] >= 0 ? u.fresh_[std::size_t(u.fresh_of_[nb])].stats.tolerance
                                             : leaves_[nb].stats.tolerance;
                });
                for (const auto& [a, m] : f->meshed)
                    if (a == around) {
                        u.meshes_[i] = m;
                        reused.fetch_add(1, std::memory_order_relaxed);
                        return false;  // a look-up, not a mesh
                    }
            }
            std::vector<BrickLeaf> near;
            for_each_neighbour(k, [&](std::size_t nb) {
                const std::vector<BrickLeaf>& l = leaves_of(nb);
                near.insert(near.end(), l.begin(), l.end());
            });
            const bool warm = f == nullptr || f->faces.has_value();
            if (f != nullptr && f->faces) reused.fetch_add(1, std::memory_order_relaxed);
            u.meshes_[i] = detail::collapse_region(source_, copy_box(k), boxes_[k], near, inner,
                                                   padding_, f);
            if (f != nullptr) f->meshed.emplace_back(around, u.meshes_[i]);
            return warm;
        },
        measured);
    kept.mesh_cost.learn(times.ms);
    used(u.mesh_, first, n);
    u.meshed_ += n;
    return ran + n;
}

ChunkUpdate ChunkedMesher::commit(StagedUpdate&& u) {
    check_staged(u);
    if (!u.ready()) throw std::logic_error("chunked mesher: commit of an update not ready");
    params_.adaptive->brick_tolerance = std::move(u.field_);
    for (std::size_t i = 0; i < u.decide_.size(); ++i)
        leaves_[u.decide_[i]] = std::move(u.fresh_[i]);
    ChunkUpdate out;
    for (std::size_t i = 0; i < u.mesh_.size(); ++i) {
        const std::size_t k = u.mesh_[i];
        if (!same_mesh(meshes_[k], u.meshes_[i])) out.changed.push_back(k);
        meshes_[k] = std::move(u.meshes_[i]);
    }
    stats_.decided = u.decide_.size();
    stats_.leaves_changed = u.leaves_changed_;
    stats_.skipped = std::size_t(std::count(u.skipped_.begin(), u.skipped_.end(), 1));
    stats_.meshed = u.mesh_.size() - stats_.skipped;
    stats_.fine_reused = u.fine_reused_;
    stats_.fine_bytes = kept_->bytes;
    out.remeshed = std::move(u.mesh_);
    ++generation_;
    u = StagedUpdate();
    return out;
}

StagedUpdate ChunkedMesher::stage_level_of_detail(
    std::function<double(const CellBox&)> brick_tolerance) const {
    if (!params_.adaptive)
        throw InvalidInput("chunked mesher: a level of detail needs the adaptive mesher");
    std::vector<std::size_t> again;
    for (std::size_t b = 0; b < boxes_.size(); ++b) {
        const double t = tolerance(b, brick_tolerance);
        if (!(t >= 0) || !std::isfinite(t))
            throw InvalidInput("adaptive regions: a brick's tolerance must be a finite "
                               "number of voxels ≥ 0");
        if (t != leaves_[b].stats.tolerance) again.push_back(b);
    }
    return stage(std::move(again), {}, std::move(brick_tolerance));
}

ChunkUpdate ChunkedMesher::set_level_of_detail(
    std::function<double(const CellBox&)> brick_tolerance) {
    StagedUpdate u = stage_level_of_detail(std::move(brick_tolerance));
    advance(u, 0);
    return commit(std::move(u));
}

RegionMesh ChunkedMesher::stitched() const { return stitch_regions(meshes_); }

}  // namespace isoray
