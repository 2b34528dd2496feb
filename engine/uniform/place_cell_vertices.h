#pragma once
// Per-cell vertex placement of the uniform mesher (step 5 of dual_contour.h;
// stage 3, place, of docs/method.md, for the cells of stage 4): the positions of a classified cell's planned vertices,
// exactly on the trilinear surface and strictly inside the cell, and the
// tie ladder for cells whose exact surface piece has no interior point.
// Internal to engine/uniform (namespace detail), with its own tests
// (tests/engine/uniform/place_cell_vertices_test.cpp).

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <initializer_list>

#include "engine/cell/cell_field.h"
#include "engine/cell/classify_cell.h"
#include "engine/cell/place_points.h"
#include "engine/uniform/plan_cell_vertices.h"

namespace isoray::detail {

// A classified cell with its vertex plan: what placement reads.
struct PlannedCell {
    CellCorners corners;
    CellValues values{};  // corner values minus the isovalue
    CellTopology topo;
    CellVertexPlan plan;
};

// A cell's placed vertices (cell-local), which of them are tie vertices,
// and the points they were chosen from. Filled in place, not returned: the
// fill pass keeps one per task and reuses it cell after cell (CellPoints
// alone is 1.5 KB).
struct CellVertexPositions {
    std::array<Eigen::Vector3d, kMaxCellVertices> pos{};
    std::array<bool, kMaxCellVertices> is_tie{};
    CellPoints points;
};

struct PlaceCellVerticesParams {
    PlacementMode placement = PlacementMode::Projected;
    // Embedded meshes: cone apexes fitted (PlacementParams::fit_cone), and
    // every cell's vertices kept tie_depth inside it, as for ties.
    bool embedded = true;
    // Least depth (cell units) a vertex needs so that float32 rounding of
    // the written file keeps it inside its cell (detail/tie_depth.h).
    double tie_depth = 1e-9;
    Eigen::Vector3d spacing = Eigen::Vector3d::Ones();  // world units per voxel
};

struct PlaceCellVerticesStats {
    std::size_t attachment_fallbacks = 0;  // vertices left on a stand-in
    std::size_t placement_fallbacks = 0;   // place_cell_points fallbacks
    std::size_t tie_vertices = 0;          // placed on the perturbed surface
    std::size_t shallow_tie_vertices = 0;  // nearer the boundary than tie_depth
    std::size_t cone_refits = 0;
};

// Positions of w's planned vertices (see the .cpp for the tie ladder).
void place_cell_vertices(const PlannedCell& w, const PlaceCellVerticesParams& params,
                         CellVertexPositions& out, PlaceCellVerticesStats& st);

// Fans and pillows of split components fold over when their centre sits
// badly: moves centres to the points of their components that best align
// the inner faces with −∇f (same faces, still exact). w.plan's inner faces
// are rebuilt for the positions chosen.
void unfold_inner_faces(PlannedCell& w, std::array<Eigen::Vector3d, kMaxCellVertices>& pos);

// Whether the perturbed cell p keeps w's tie topology (components, corner
// regions, edge components, loops): the tie ladders stop where it does not.
inline bool same_tie_topology(const CellTopology& p, const CellTopology& w) {
    return p.component_count == w.component_count && p.corner_region == w.corner_region &&
           p.edge_component == w.edge_component && p.loop_count == w.loop_count;
}

// Points closer than this to the cell boundary (cell units) are moved: a
// vertex on a face, edge or corner (ties, tangencies) would coincide with
// its neighbour's.
constexpr double kMinDepth = 0.02;
// A vertex closer than this to its cell's boundary (cell units) is taken as
// lying on it (a tie), and is re-placed on the perturbed surface.
constexpr double kTieDepth = 1e-9;
// Smallest distance (cell units) between two vertices of one cell: far
// above double rounding at any grid coordinate (cell indices < 2^20 leave
// ~1e-10 of relative precision), far below any feature worth keeping.
constexpr double kMinSeparation = 1e-9;
// Perturbation of the isovalue for ties, relative to the cell's max|T|: the
// first and the largest tried (see place_cell_vertices).
constexpr double kTieOffset = 1e-8;
constexpr double kTieOffsetMax = 1e-3;
// Float32 steps that no three vertices of a tie cell may come closer to
// one line than (a rounded corner moves less than one step).
constexpr double kTieLineSteps = 4;


// The root of f on segment a → b whose two sides are the regions of
// component `comp`, nearest the segment's middle.
bool root_on_component(const CellValues& t, const TrilinearMonomials& m, const CellTopology& topo,
                       int comp, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       Eigen::Vector3d& out);

// root_on_component on cut edge e shrunk toward the cell centre by the
// fraction h (a segment parallel to e).
bool root_on_shrunk_edge(const CellValues& t, const TrilinearMonomials& m, const CellTopology& topo,
                         int comp, int e, double h, Eigen::Vector3d& out);

// Candidate points of component `comp`: for each of its cut edges, the
// edge shrunk toward the cell centre by each fraction h of `shrink` is a
// segment parallel to it; every root there with the component's two regions
// on its sides is passed to `visit(y)`, edges in order, then h in order.
template <class Visit>
void for_each_component_point(const CellValues& t, const TrilinearMonomials& m,
                              const CellTopology& topo, int comp,
                              std::initializer_list<double> shrink,
                              Visit&& visit) {
    for (int e = 0; e < 12; ++e) {
        if (!((topo.components[std::size_t(comp)].edge_mask >> e) & 1)) continue;
        for (double h : shrink) {
            Eigen::Vector3d y = Eigen::Vector3d::Zero();  // written on success
            if (root_on_shrunk_edge(t, m, topo, comp, e, h, y)) visit(y);
        }
    }
}


}  // namespace isoray::detail
