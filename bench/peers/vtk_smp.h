#pragma once
// VTK's SMP backend selection, behind a C++17 translation unit: VTK 9.1's
// vtkSMPTools.h declares constructors with template-ids
// (`vtkSMPTools_FunctorInternal<Functor, false>(const ...&)`), which C++20
// (DR 2237) forbids and GCC 12 rejects, so it cannot be included from
// isoray's C++20 code.

namespace isoray::peers {

//! The SMP backend vtkSMPTools uses now ("Sequential", "STDThread", "TBB",
//! "OpenMP").
const char* vtk_smp_backend();

//! Switches vtkSMPTools to `backend`; false if VTK was built without it.
bool set_vtk_smp_backend(const char* backend);

}  // namespace isoray::peers
