#pragma once
//! \file
//! \brief Uniform-grid exact dual contouring: the full-resolution reference
//! mesh whose vertices lie exactly on the trilinear interpolant's isosurface
//! (Sreevalsan-Nair, Linsen & Hamann, GRAPP 2006 / JVRB 2007, with Ju et
//! al. 2002's dual quads; see plan_cell_vertices.h for how tunnels and
//! doubly-crossed faces stay manifold).
//!
//! Stage 4 (mesh) of docs/method.md, in these steps, each data-parallel and
//! lock-free, output bit-identical for any thread count (one source file
//! per step: find_active_cells.cpp 1–2, plan_cells.cpp 3, count_faces.cpp
//! 4, untangle_pillows.cpp with place_cell_vertices.cpp and fill_mesh.cpp
//! 5, finish_mesh.cpp 6; the Mesher that runs them is in
//! detail/mesher.h):
//! 1. Every sample's sign, one bit each, in one straight read of the volume.
//! 2. Active cells (corners of both signs) row by row, 64 cells per word
//!    operation on the sign bits of the row's four sample lines: count →
//!    scan → fill, giving one sorted list (no per-voxel index array, no
//!    hash map).
//! 3. Per active cell: classify (classify_cell) and plan its vertices
//!    (plan_cell_vertices); the active-cell entry keeps what the face passes
//!    need (signs, cut edges, edge → vertex map, contour segments per face).
//!    Count vertices → scan → offsets.
//! 4. Per active cell: count the faces it owns (its inner faces, the quads of
//!    its three V0 edges, fill polygons on its three high faces, boundary
//!    polygons on the volume's box) → scan → offsets. Neighbours are found
//!    by per-row cursors into the sorted list.
//! 5. Per active cell: classify again, place its points (place_points),
//!    write vertices and faces at their offsets. (Classifying twice costs
//!    less than buffering every placed vertex between the passes, which
//!    was the largest allocation after the volume.) A cell whose signs
//!    leave its topology open takes the one step 3 kept for it instead:
//!    its general classification is the expensive part, and such cells are
//!    few (7 % of brainsmall's, none of a smooth analytic field's).
//! 6. Clean-up: diamonds split (embedded), quads to triangles, coincident
//!    tie vertices welded, the statistics.
//!
//! Faces, embedded (the default, `embedded`; docs/self-intersections.md):
//! each owned cut edge's exact crossing is a vertex too (written by the
//! cell at the edge's low end, numbered after its own vertices); each
//! contour segment on a high face is a diamond of the two cells' vertices
//! and its two crossings, split at the end along its chord or, where that
//! crosses the face inside it, its dual edge; box segments are triangles
//! to the crossings; tube pillows run over the crossings and are checked
//! exactly, as are the cones of cells with several vertices.
//!
//! Faces, plain (`embedded = false`): around every cut interior grid edge a
//! quad of the four cells' attachment vertices, normals from the positive
//! (≥ iso) to the negative side; across every interior face segment whose ends attach to different
//! vertices a fill polygon; inside split components fans and pillows.
//! Quads are kept, or (FaceKind::Triangles) split by split_quads after all
//! other triangles. A surface that leaves the volume ends on the box: one vertex per
//! cut box edge at its exact crossing and polygons from the dual vertices
//! to it; `close_boundary` instead pads the volume virtually with one layer
//! of its minimum value, which closes every surface.
//!
//! Memory: the sorted active-cell list (40 bytes per active cell) and the
//! kept topologies (288 bytes per cell that is not sign-determined), both
//! freed before the clean-up, per-row offsets, one bit per cell while the
//! list is built, one bit per sample until the box crossings are found,
//! and the output; never a copy of the volume.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/mesh/indexed_mesh.h"
#include "engine/cell/place_points.h"
#include "engine/volume/volume.h"
#include "octree/parallel.h"

namespace isoray {

enum class FaceKind : std::uint8_t { Triangles, Quads };

struct DualContourParams {
    double isovalue = 0.0;  //!< field units; value ≥ iso is positive
    PlacementMode placement = PlacementMode::Projected;
    FaceKind faces = FaceKind::Triangles;
    //! Pad the volume with one layer of its minimum value (below iso for any
    //! non-empty surface), so that every surface is closed.
    bool close_boundary = false;
    //! An embedded mesh (issue 19, docs/self-intersections.md): every
    //! triangle lies in one cell (a cone from the cell's vertex to its
    //! loop's edge crossings), so no two faces cross; vertices are the cells'
    //! exact points and the exact crossings of the cut edges.
    bool embedded = true;
    ExecutionPolicy policy = ExecutionPolicy::Parallel;
};

struct DualContourStats {
    //! 8³-cell blocks, and those whose samples have both signs (a census of
    //! how much of the volume the surface touches).
    std::size_t blocks = 0;
    std::size_t active_blocks = 0;
    std::size_t active_cells = 0;
    std::size_t tunnel_cells = 0;
    std::size_t split_components = 0;
    std::size_t vertices = 0;
    std::size_t boundary_vertices = 0;  //!< crossings on the volume's box
    std::size_t triangles = 0;
    std::size_t quads = 0;
    std::size_t fill_polygons = 0;
    std::size_t inner_triangles = 0;
    //! Attachment points that no ray near their edge could place on their
    //! component; each took the component's point nudged toward the edge.
    std::size_t attachment_fallbacks = 0;
    std::size_t placement_fallbacks = 0;  //!< place_points fallbacks
    std::size_t inconsistent_loops = 0;   //!< must stay 0 (tested)
    //! Vertices placed on the perturbed surface f = iso − ε because the exact
    //! surface piece in their cell has no interior point (ties): ε starts at
    //! 1e-8·max|T| of the cell and grows tenfold, to at most 1e-3·max|T|,
    //! while the cell keeps its tie topology, until the vertex lies far
    //! enough inside its cell (64 float32 steps of the largest world
    //! coordinate) that rounding the written file to float32 cannot make it
    //! meet a neighbour's.
    std::size_t tie_vertices = 0;
    //! Vertices of tie and near-tie cells that stay closer to their cell's
    //! boundary than float32 rounding of the written coordinates can
    //! resolve, or on one line with two of their component's (no ε up to
    //! the largest kept the cell's topology, or none placed them); 0 on
    //! the tested fields, a margin rather than a collapse on real volumes.
    std::size_t shallow_tie_vertices = 0;
    //! Vertices welded onto an equal one: ties (samples equal to iso) whose
    //! surface piece in a cell has no interior point (see finish_mesh.cpp).
    std::size_t welded_vertices = 0;
    //! Pieces of the mesh whose positive side holds only samples equal to
    //! iso (e.g. one sample at iso among lower ones). Kept: under the tie
    //! convention iso − 0⁺ each is a small closed surface around them.
    std::size_t zero_volume_components = 0;
    std::size_t dropped_faces = 0;  //!< faces collapsed by the weld above
    //! Embedded meshes: crossings of interior cut edges (vertices beside the
    //! cells' and the box crossings), and face segments whose diamond split
    //! along its chord (two triangles with one cell vertex each).
    std::size_t edge_points = 0;
    std::size_t chord_diamonds = 0;
    //! Embedded meshes: cells whose own triangles crossed with the first
    //! vertices chosen (a tube's pillow, or the cones of two components
    //! meeting at a saddle at iso), and those no other choice of vertices
    //! untangled (their triangles cross: 0 on the tested volumes).
    std::size_t tangled_pillows = 0;
    std::size_t tangled_pillows_left = 0;
    //! Embedded: cell vertices moved for a better cone (PlacementParams::
    //! fit_cone; docs/self-intersections.md).
    std::size_t cone_refits = 0;
    //! Wall time of the passes of the file comment (steady clock), seconds:
    //! for benchmarks' per-stage counters and the CLI's stats, never for
    //! tests.
    struct Seconds {
        double find_cells = 0;   //!< steps 1–2
        double plan_cells = 0;   //!< step 3
        double count_faces = 0;  //!< step 4, with the box crossings
        double fill = 0;         //!< step 5
        double finish = 0;       //!< step 6
    } seconds;
};

struct DualContourResult {
    IndexedMesh mesh;
    DualContourStats stats;
};

//! \brief Memory kept between calls of dual_contour, for callers that
//! extract again and again (an isovalue slider, animation frames, a
//! benchmark's repetitions).
//!
//! Why: a first write to a fresh 4 KiB page is a page fault (its cost on
//! the benchmark VM is in docs/performance.md), and every call allocates its buffers afresh (the large
//! ones come from mmap and go back to the kernel when freed). A call given
//! a workspace takes its internal buffers from it and leaves them there,
//! emptied, and writes its mesh into the buffers of the last result handed
//! back by recycle(), so a repeated extraction of a like-sized volume
//! touches no fresh page. The trade: those buffers stay allocated between
//! calls (capacity_bytes()), and within a call the ones a plain call frees
//! early (the active-cell list before the clean-up) stay too, so the peak
//! is higher.
//!
//! The mesh is bit-identical with and without a workspace, whatever ran
//! in it before (tested). One workspace serves one call at a time.
class DualContourWorkspace {
public:
    DualContourWorkspace();
    ~DualContourWorkspace();
    DualContourWorkspace(DualContourWorkspace&&) noexcept;
    DualContourWorkspace& operator=(DualContourWorkspace&&) noexcept;

    //! Takes a finished result's buffers (its mesh) for the
    //! next call's mesh, where they are larger than the ones kept already;
    //! `result` is left empty.
    void recycle(DualContourResult&& result);
    //! Bytes of buffer capacity held.
    std::size_t capacity_bytes() const;
    //! Frees every buffer.
    void release();

    //! The buffers; defined in detail/mesher.h, used by the mesher only.
    struct Buffers;

private:
    std::unique_ptr<Buffers> buffers_;
    friend DualContourResult dual_contour(const VolumeView&,
                                          const DualContourParams&,
                                          DualContourWorkspace&);
};

//! \throw InvalidInput if any dimension is < 2 or the isovalue is not
//!        finite. An isovalue outside the data range gives an empty mesh.
DualContourResult dual_contour(const VolumeView& volume,
                               const DualContourParams& params = {});

//! As above, with the buffers of `workspace` (see DualContourWorkspace).
DualContourResult dual_contour(const VolumeView& volume,
                               const DualContourParams& params,
                               DualContourWorkspace& workspace);

}  // namespace isoray
