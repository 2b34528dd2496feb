#include "engine/uniform/dual_contour.h"

#include "engine/uniform/detail/mesher.h"
#include "engine/detail/stopwatch.h"

// The uniform mesher's entry points and its pass sequence (Mesher::run);
// each pass is in its own file (engine/uniform/*.cpp, see detail/mesher.h).

namespace isoray::detail {

FineMesh Mesher::run() {
    if (ws_) {
        move_emptied(sign_bits_, ws_->sign_bits);
        move_emptied(row_offset_, ws_->row_offset);
        move_emptied(cells_, ws_->cells);
        move_emptied(chunks_, ws_->chunks);
        // Not emptied: its per-chunk vectors are, by the plan pass.
        kept_topology_ = std::exchange(ws_->kept_topology, {});
        move_emptied(boundary_keys_, ws_->boundary_keys);
        move_emptied(suspect_, ws_->suspect);
        move_emptied(vertex_cell_, ws_->vertex_cell);
    }
    FineMesh out;
    auto& seconds = out.stats.seconds;
    Stopwatch stopwatch;
    find_active_cells(out.stats);
    seconds.find_cells = stopwatch.lap();
    plan_cells(out.stats);
    seconds.plan_cells = stopwatch.lap();
    collect_boundary_vertices();
    put_back(sign_bits_, slot(&Buffers::sign_bits));  // its last reader
    count_faces();
    seconds.count_faces = stopwatch.lap();
    const Stats cell_stats = fill(out);
    seconds.fill = stopwatch.lap();
    finish(out, cell_stats);
    seconds.finish = stopwatch.lap();
    put_back(boundary_keys_, slot(&Buffers::boundary_keys));
    put_back(suspect_, slot(&Buffers::suspect));
    return out;
}

}  // namespace isoray::detail

namespace isoray {

namespace {

detail::FineMesh run_mesher(const VolumeView& volume,
                            const DualContourParams& params,
                            DualContourWorkspace::Buffers* ws, bool record_cells,
                            const detail::GridFrame* frame = nullptr) {
    const auto& d = volume.dims();
    if (d.x() < 2 || d.y() < 2 || d.z() < 2)
        throw InvalidInput("dual_contour: every dimension needs at least 2 "
                           "samples");
    if (!std::isfinite(params.isovalue))
        throw InvalidInput("dual_contour: isovalue must be finite");
    return detail::Mesher(volume, params, ws, record_cells, frame).run();
}

}  // namespace

DualContourResult dual_contour(const VolumeView& volume,
                               const DualContourParams& params) {
    // The base of the FineMesh: vertex_cell and vertex_edge were not filled.
    return std::move(run_mesher(volume, params, nullptr, false));
}

DualContourResult dual_contour(const VolumeView& volume,
                               const DualContourParams& params,
                               DualContourWorkspace& workspace) {
    if (!workspace.buffers_)
        workspace.buffers_ = std::make_unique<DualContourWorkspace::Buffers>();
    return std::move(run_mesher(volume, params, workspace.buffers_.get(), false));
}

detail::FineMesh detail::dual_contour_with_cells(const VolumeView& volume,
                                                 const DualContourParams& params,
                                                 const GridFrame* frame) {
    return run_mesher(volume, params, nullptr, true, frame);
}

DualContourWorkspace::DualContourWorkspace() = default;
DualContourWorkspace::~DualContourWorkspace() = default;
DualContourWorkspace::DualContourWorkspace(DualContourWorkspace&&) noexcept =
    default;
DualContourWorkspace& DualContourWorkspace::operator=(
    DualContourWorkspace&&) noexcept = default;

void DualContourWorkspace::recycle(DualContourResult&& result) {
    if (!buffers_) buffers_ = std::make_unique<Buffers>();
    // A slot keeps the larger of its buffer and the result's.
    const auto keep = [](auto& slot, auto& v) {
        if (v.capacity() > slot.capacity()) detail::move_emptied(slot, v);
    };
    keep(buffers_->points, result.mesh.points_world);
    keep(buffers_->triangles, result.mesh.triangles);
    keep(buffers_->quads, result.mesh.quads);
    result = DualContourResult();
}

std::size_t DualContourWorkspace::capacity_bytes() const {
    return buffers_ ? buffers_->bytes() : 0;
}

void DualContourWorkspace::release() { buffers_.reset(); }

}  // namespace isoray

