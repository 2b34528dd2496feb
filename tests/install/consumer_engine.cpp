// The whole installed engine: meshes a generated torus with extract, writes
// it (isoray::io) and scores the file as written (isoray::quality). Exits 0
// only if the file is a closed 2-manifold of one component with genus 1.
#include <cstdio>
#include <filesystem>
#include <string>

#include "engine/extract.h"
#include "engine/io/read_polygon_soup.h"
#include "engine/io/write_mesh.h"
#include "engine/quality/score_quality.h"
#include "engine/volume/generate_volume.h"

int main(int argc, char** argv) {
    const std::filesystem::path out =
        std::filesystem::path(argc > 1 ? argv[1] : ".") / "torus.ply";
    const isoray::GeneratedVolume g = isoray::generate_volume("gen:torus:24");
    const isoray::ExtractResult r =
        isoray::extract(g.volume.view(), {.isovalue = g.default_isovalue});
    isoray::write_mesh(r.mesh, out, {});
    const isoray::TopologyReport t =
        isoray::score_quality(isoray::read_polygon_soup(out).mesh).topology;
    std::printf("%zu components, genus %lld, closed %d\n", t.components,
                t.genus.value_or(-1), int(t.is_closed));
    return t.components == 1 && t.genus == 1 && t.is_closed ? 0 : 1;
}
