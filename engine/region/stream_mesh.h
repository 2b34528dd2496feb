#pragma once
//! \file
//! \brief Meshing a grid larger than memory: brick by brick in z-major
//! order, each brick a region of docs/regions.md read from the source on
//! its own, with output streamed to a sink (docs/out-of-core.md). Only a
//! front is held: the bricks in flight, and the vertices that a brick still
//! to come can share.
//!
//! **The mesh** equals the whole grid's region mesh — uniform:
//! `mesh_region(source, cell_grid(...), DualContourParams)`; adaptive:
//! `mesh_region(source, cell_grid(...), AdaptiveRegionParams)` with the same
//! brick size — vertex for vertex and face for face, up to the order:
//! vertices are numbered in the order bricks first use them, faces come in
//! brick order (within a brick, the region's order). The same bits for any
//! thread count and any memory limit.
//!
//! **Vertices across bricks.** A vertex is used only by faces whose owner
//! cell is at or above its key's position (VertexKeys::at) on every axis,
//! and at most one cell above for uniform meshes, 2·kBrickHalo cells for
//! adaptive ones (a coarse vertex counts at its leaf's representative). So
//! once the brick holding that farthest owner is meshed, the vertex is
//! forgotten. A vertex met again after that would be an error of that
//! bound: it throws std::logic_error instead of writing a duplicate.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <variant>
#include <vector>

#include "engine/mesh/indexed_mesh.h"
#include "engine/region/decide_brick_leaves.h"
#include "engine/region/mesh_region.h"
#include "engine/uniform/dual_contour.h"
#include "engine/volume/sample_source.h"

namespace isoray {

//! Where stream_mesh sends the mesh, in order: vertices (numbered from 0 in
//! the order given) with their keys (mesh_region.h), and the faces that use
//! them, always after their vertices.
class MeshSink {
public:
    virtual ~MeshSink() = default;
    virtual void add_vertices(std::span<const Eigen::Vector3d> points_world,
                              std::span<const std::uint64_t> keys) = 0;
    virtual void add_faces(
        std::span<const std::array<std::uint32_t, 3>> triangles,
        std::span<const std::array<std::uint32_t, 4>> quads) = 0;
};

//! A sink that keeps the mesh in memory (tests, meshes that fit).
class MeshCollector final : public MeshSink {
public:
    void add_vertices(std::span<const Eigen::Vector3d> points_world,
                      std::span<const std::uint64_t> keys) override;
    void add_faces(
        std::span<const std::array<std::uint32_t, 3>> triangles,
        std::span<const std::array<std::uint32_t, 4>> quads) override;
    IndexedMesh mesh;
    std::vector<std::uint64_t> vertex_key;  //!< per vertex
};

struct StreamMeshParams {
    //! Uniform (DualContourParams) or adaptive (AdaptiveRegionParams, whose
    //! brick is the brick size and whose brick_tolerance may vary the
    //! tolerance; its progress is not called). Their policy says whether
    //! bricks are meshed in parallel.
    std::variant<DualContourParams, AdaptiveRegionParams> mesh{};
    //! Uniform meshes: cells per brick side, ≥ 4.
    int brick = 64;
    //! Bytes the bricks in flight may take (their samples and the mesher's
    //! work on them, by the estimate stream_mesh_brick_bytes); 0: no limit
    //! (two bricks a thread). The vertices held for later bricks, bounded
    //! by the surface in about one layer of bricks, come on top.
    std::size_t max_bytes = 0;
    //! The bricks meshed: [first_brick, end_brick) in z-major order (x
    //! fastest), clamped to the grid's; the default is every brick. The
    //! mesh of a range is the faces its bricks own, with their vertices
    //! numbered in first use: ranges cut anywhere concatenate into the whole
    //! grid's stream (once each vertex is numbered by the range that uses it
    //! first), as the MPI mesher does.
    std::size_t first_brick = 0;
    std::size_t end_brick = std::size_t(-1);
    //! Called after each brick, from the calling thread: (bricks done, bricks).
    std::function<void(std::size_t, std::size_t)> progress{};
};

struct StreamMeshStats {
    std::size_t bricks = 0;            //!< meshed (the range's)
    std::size_t surface_bricks = 0;    //!< bricks that own a face
    std::size_t bricks_in_flight = 0;  //!< meshed at once
    std::size_t brick_bytes = 0;       //!< the estimate for one brick
    std::size_t vertices = 0;
    std::size_t triangles = 0;
    std::size_t quads = 0;
    //! The most vertices held at once for bricks still to come.
    std::size_t peak_front_vertices = 0;
    std::size_t samples_read = 0;  //!< by the bricks' reads, halos included
};

//! The estimate of the bytes one brick of `brick`³ cells takes while it is
//! meshed: its copy's samples of `dtype` and the mesher's work per cell of
//! the copy (uniform or adaptive), an upper bound of what was measured on
//! random fields (docs/performance.md).
std::size_t stream_mesh_brick_bytes(int brick, DType dtype, bool adaptive);

//! Meshes every cell of `source`'s grid brick by brick into `sink`.
//! The source's value_range() is asked first (with a file source, a pass
//! over the file that also refuses non-finite samples), so bad samples fail
//! before anything reaches the sink. An empty grid or one the surface misses
//! gives no vertex and no face.
//! \throw InvalidInput for bad parameters (as mesh_region; a brick size
//! below 4; a memory limit that holds no brick, saying what one needs).
StreamMeshStats stream_mesh(const SampleSource& source,
                            const StreamMeshParams& params, MeshSink& sink);

}  // namespace isoray
