#pragma once
//! \file
//! \brief Stage of the dual mesher: which vertices one cell contributes and
//! how its cut edges attach to them, so that the dual mesh is a closed
//! 2-manifold with the trilinear topology (tunnels as real tubes).
//!
//! Dual contouring joins, around every cut grid edge, one vertex from each of
//! the four cells sharing it (Ju et al. 2002). With one vertex per boundary
//! loop (Nielson's dual marching cubes, Schaefer–Ju–Warren 2007) this is a
//! manifold for disk-like loops, but not for
//! - a component with several loops (tunnels 4.1.2, 6.1.2, 7.4.2, 10.1.2,
//!   12.1.2, 13.5.2 and the multi-loop sheet of 13.4): one vertex per loop
//!   caps the tube with two disks, one vertex per component pinches it;
//! - a loop that crosses the same face twice (an ambiguous face joining the
//!   loop's side): two such cells back to back put one dual edge into four
//!   quads, the known non-manifold case of dual marching cubes.
//!
//! isoray's plan: a **simple** loop (its component has one loop and the loop
//! crosses every face at most once) gets one vertex, the component's point.
//! Every other component is **split**: each of its cut edges gets its own
//! attachment vertex near the edge's crossing, and the cell adds inner
//! faces that close the attachments up with the component's topology:
//! - one loop: a fan from the component point (a disk);
//! - b ≥ 2 loops: a "pillow": each loop is cut into a front and a back arc,
//!   the front arcs are chained by connector edges into a front polygon and
//!   the back arcs into a back polygon using the same connectors reversed;
//!   each polygon is fanned from its own centre vertex. Front ∪ back is a
//!   sphere with b holes, i.e. the component (a tube for b = 2).
//! Between cells, a face segment whose two ends attach to different vertices
//! on either side gets a fill polygon (see dual_contour.h), so the fans and
//! the quads meet edge to edge.
//!
//! Orientation: quads follow the sign of their grid edge (normals from the
//! positive to the negative side); inner faces are oriented to traverse each
//! shared edge opposite to the fill polygon, computed from the same rule
//! (`cell_precedes_neighbour`).

#include <array>
#include <cstdint>

#include "engine/cell/classify_cell.h"

namespace isoray {

inline constexpr int kMaxCellVertices = 24;
inline constexpr int kMaxInnerTriangles = 40;

//! Embedded plans (issue 19, docs/self-intersections.md): an inner
//! triangle's vertex id kEdgePoint + e is the crossing on cut edge e (a
//! vertex shared with the cells around that edge), not a cell vertex.
inline constexpr int kEdgePoint = 32;
//! Embedded plans: `edge_vertex` of the cut edges of a multi-loop
//! component, whose rim triangles are all its own inner faces.
inline constexpr int kTubeEdge = 31;

enum class CellVertexRole : std::uint8_t {
    Component,  //!< a simple loop's vertex, or the fan centre of a split disk
    Attachment,  //!< the attachment of one cut edge of a split component
    Front,       //!< pillow front centre (components with ≥ 2 loops)
    Back,        //!< pillow back centre
};

struct CellVertexSlot {
    CellVertexRole role = CellVertexRole::Component;
    std::int8_t component = -1;
    std::int8_t edge = -1;  //!< the cut edge, for attachments
};

struct CellVertexPlan {
    std::uint8_t vertex_count = 0;
    std::array<CellVertexSlot, kMaxCellVertices> vertices{};
    //! Local vertex each cut edge attaches to; -1 for edges not cut.
    std::array<std::int8_t, 12> edge_vertex{};
    //! Inner triangles (local vertex ids, oriented); filled by
    //! `build_inner_faces` once positions are known.
    std::uint8_t triangle_count = 0;
    std::array<std::array<std::int8_t, 3>, kMaxInnerTriangles> triangles{};
    std::uint8_t split_components = 0;
    //! Loops whose face crossings disagree on orientation: impossible for a
    //! correct topology; counted so that tests can assert it stays 0.
    std::uint8_t inconsistent_loops = 0;
};

//! True iff, in the quad around cut edge `edge` of a cell C (oriented by the
//! edge's sign: normal from positive to negative), C is immediately followed
//! by the neighbour across `face` (one of the two faces containing `edge`).
//! \param low_end_positive sign of the edge's first corner (cube.h).
bool cell_precedes_neighbour(int edge, int face, bool low_end_positive);

//! Vertices and attachments; no positions needed.
//!
//! `embedded` (the cell-local mesh of docs/self-intersections.md): every
//! one-loop component is simple, however often its loop crosses a face
//! (each face segment gets its own pair of triangles there, so no dual edge
//! repeats), and a multi-loop component gets its front and back centres but
//! no attachments: its pillow runs over the crossings of its cut edges
//! (kEdgePoint ids) and its edges map to kTubeEdge.
CellVertexPlan plan_cell_vertices(const CellTopology& topology,
                                  bool embedded = false);

//! Number of inner triangles `build_inner_faces` will add (known before
//! positions, for counting passes); the same for both kinds of plan.
int inner_triangle_count(const CellTopology& topology, bool embedded = false);

//! Adds the oriented inner faces of every split component. Positions
//! (cell-local) of the plan's vertices, and for an embedded plan those of
//! the cut edges' crossings (`edge_points`, by edge), choose where pillow
//! loops are cut into arcs (near the front and back centres).
void build_inner_faces(const CellTopology& topology,
                       const std::array<Eigen::Vector3d, kMaxCellVertices>&
                           position_local,
                       CellVertexPlan& plan,
                       const std::array<Eigen::Vector3d, 12>* edge_points =
                           nullptr);

}  // namespace isoray
