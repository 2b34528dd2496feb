// Compiled as C++17: see vtk_smp.h.
#include "vtk_smp.h"

#include <vtkSMPTools.h>

namespace isoray::peers {

const char* vtk_smp_backend() { return vtkSMPTools::GetBackend(); }

bool set_vtk_smp_backend(const char* backend) {
    return vtkSMPTools::SetBackend(backend);
}

}  // namespace isoray::peers
