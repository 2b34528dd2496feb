#pragma once
//! \file
//! \brief The OpenMesh mesh type isoray hands out for I/O and half-edge
//! analysis. Extraction itself produces the lighter `IndexedMesh`;
//! `to_openmesh` converts.

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

namespace isoray {

struct IsoTraits : public OpenMesh::DefaultTraits {
    using Point = OpenMesh::Vec3d;   //!< world units, double precision
    using Normal = OpenMesh::Vec3d;
};

//! Polygon mesh (triangles and quads) with double-precision points.
using IsoMesh = OpenMesh::PolyMesh_ArrayKernelT<IsoTraits>;

}  // namespace isoray
