#include <unistd.h>

#include "score_commands.h"

#include "input_options.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "engine/quality/compare_methods.h"
#include "engine/exceptions.h"
#include "engine/volume/generate_volume.h"
#include "engine/io/read_polygon_soup.h"
#include "engine/io/read_volume.h"
#include "engine/quality/score_quality.h"
#include "engine/volume/volume.h"
#include "octree/parallel.h"
#include "progress.h"

namespace isoray::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Volume input flags, as for `isoray mesh`, plus the isovalue.
struct VolumeFlags : InputOptions {
    std::optional<double> iso;

    void add_to(CLI::App* app, bool required) {
        InputOptions::add_to(app, required);
        app->add_option("--iso", iso,
                        "isovalue (default: the input's suggested one)");
    }

    double isovalue(const LoadedVolume& in) const {
        return choose_isovalue(iso, in.suggested_isovalue, value_range(in.volume.view()));
    }
};

struct ScoreOptions {
    std::string mesh;
    VolumeFlags volume;
    std::string json;
    bool no_self_intersections = false;
    int threads = 0;
};

struct CompareOptions {
    VolumeFlags volume;
    std::vector<double> tolerances;
    std::string report;
    bool no_self_intersections = false;
    int threads = 0;
};

// Progress lines on stderr (stdout keeps the results), only when stderr is
// a terminal, like the other commands.
class Progress {
public:
    void operator()(const std::string& what) const {
        if (!enabled_) return;
        std::fprintf(stderr, "[isoray %7.2fs] %s\n",
                     std::chrono::duration<double>(Clock::now() - t0_).count(),
                     what.c_str());
        std::fflush(stderr);
    }

private:
    bool enabled_ = ::isatty(STDERR_FILENO) == 1;
    Clock::time_point t0_ = Clock::now();
};

using examples::write_text;

void print_summary(const QualityReport& q) {
    const TopologyReport& t = q.topology;
    const ShapeReport& s = q.shape;
    std::cout << "vertices:   " << t.vertices << " (" << t.isolated_vertices
              << " isolated, " << t.coincident_vertices << " coincident)\n"
              << "faces:      " << t.faces << " (" << t.triangles
              << " triangles, " << t.quads << " quads; " << t.zero_area_faces
              << " zero-area, " << t.duplicate_faces << " duplicate)\n"
              << "edges:      " << t.edges << " (" << t.boundary_edges
              << " boundary in " << t.boundary_loops << " loops, "
              << t.non_manifold_edges << " non-manifold, "
              << t.inconsistently_oriented_edges << " misoriented)\n"
              << "topology:   " << t.components << " components, chi "
              << t.euler_characteristic << ", genus "
              << (t.genus ? std::to_string(*t.genus) : std::string("n/a"))
              << ", " << t.non_manifold_vertices << " non-manifold vertices\n"
              << "min angle:  min " << s.min_angle_deg.min << ", p1 "
              << s.min_angle_deg.p1 << ", p5 " << s.min_angle_deg.p5
              << ", median " << s.min_angle_deg.median << ", mean "
              << s.min_angle_deg.mean << " deg\n"
              << "slivers:    " << s.percent_min_angle_below_10 << " % < 10, "
              << s.percent_min_angle_below_20 << " % < 20, "
              << s.percent_min_angle_below_30 << " % < 30 deg\n"
              << "mean ratio: " << s.mean_ratio.mean << " (min "
              << s.mean_ratio.min << "), radius ratio " << s.radius_ratio.mean
              << "\n";
    for (const auto* a : {q.trilinear ? &*q.trilinear : nullptr,
                          q.analytic ? &*q.analytic : nullptr}) {
        if (!a) continue;
        std::cout << "distance (" << a->reference
                  << ", voxels): vertex max " << a->vertex.max << " rms "
                  << a->vertex.rms << "; two-sided max " << a->two_sided.max
                  << " rms " << a->two_sided.rms << " mean "
                  << a->two_sided.mean << "; p99 surface to mesh "
                  << a->surface_to_mesh.p99 << ", mesh to surface "
                  << a->mesh_to_surface.p99 << "; normal deviation mean "
                  << a->normal_deviation_deg.mean << " max "
                  << a->normal_deviation_deg.max << " deg\n";
    }
    if (q.self_intersections.checked)
        std::cout << "self-intersections: "
                  << q.self_intersections.intersecting_face_pairs
                  << " face pairs\n";
}

void run_score(const ScoreOptions& o) {
    if (o.threads < 0) throw UsageError("--threads must be >= 0");
    const bool has_volume = !o.volume.spec.empty();
    if (!has_volume && (o.volume.iso || !o.volume.dims.empty() ||
                        !o.volume.dtype.empty() || !o.volume.spacing.empty() ||
                        !o.volume.origin.empty() || o.volume.big_endian))
        throw UsageError("--iso and the volume options need --in VOLUME");
    ThreadLimit limit(o.threads);
    Progress progress;

    progress("reading " + o.mesh);
    const PolygonSoupResult soup = read_polygon_soup(o.mesh);
    QualityParams p{.check_self_intersections = !o.no_self_intersections};
    std::optional<LoadedVolume> in;
    if (has_volume) {
        progress("reading " + o.volume.spec);
        in = o.volume.load();
        p.volume = in->volume.view();
        p.isovalue = o.volume.isovalue(*in);
        p.field = analytic_field_for(o.volume.spec);
    }
    progress("scoring " + std::to_string(soup.mesh.face_count()) + " faces");
    const QualityReport q = score_quality(soup.mesh, p);

    std::cout << "mesh:       " << o.mesh << "\n";
    if (in) std::cout << "reference:  " << in->source << " at iso " << p.isovalue << "\n";
    if (soup.stats.fanned_polygons > 0)
        std::cout << "note:       " << soup.stats.fanned_polygons
                  << " polygons with > 4 corners were fanned into triangles\n";
    print_summary(q);

    if (!o.json.empty()) {
        nlohmann::json j;
        j["mesh"] = o.mesh;
        if (in) {
            j["reference"] = in->source;
            j["isovalue"] = p.isovalue;
        }
        j["quality"] = nlohmann::json::parse(quality_report_json(q));
        write_text(o.json, j.dump(2) + "\n");
    }
}

void run_compare(const CompareOptions& o) {
    if (o.threads < 0) throw UsageError("--threads must be >= 0");
    for (double t : o.tolerances)
        if (!(std::isfinite(t) && t > 0))
            throw UsageError("--tolerances must be positive numbers (voxels)");
    ThreadLimit limit(o.threads);
    Progress progress;

    progress("reading " + o.volume.spec);
    const LoadedVolume in = o.volume.load();
    const double iso = o.volume.isovalue(in);
    std::vector<MethodSpec> methods = standard_methods();
    for (MethodSpec& m : adaptive_methods(o.tolerances)) methods.push_back(std::move(m));

    ComparisonReport report = compare_methods(
        in.volume.view(), methods,
        {.isovalue = iso,
         .tolerances = o.tolerances,
         .field = analytic_field_for(o.volume.spec),
         .check_self_intersections = !o.no_self_intersections,
         .progress = [&](const std::string& s) { progress(s); }});
    report.source = in.source;

    progress("writing report to " + o.report);
    write_comparison_report(report, o.report);
    std::cout << comparison_report_markdown(report) << "\nreport: " << o.report
              << "\n";
}

}  // namespace

void add_score_commands(CLI::App& app) {
    auto score = std::make_shared<ScoreOptions>();
    CLI::App* s = app.add_subcommand(
        "score", "score a mesh file (PLY/OBJ/OFF/STL), optionally against a volume");
    s->add_option("MESH", score->mesh, "mesh file")->required();
    score->volume.add_to(s, false);
    s->add_option("--json", score->json, "write every metric as JSON");
    s->add_flag("--no-self-intersections", score->no_self_intersections,
                "skip the self-intersection test");
    s->add_option("--threads", score->threads, "worker threads (0 = all)");
    s->callback([score] { run_score(*score); });

    auto compare = std::make_shared<CompareOptions>();
    CLI::App* c = app.add_subcommand(
        "compare", "run MC, uniform dual and adaptive dual on one volume and "
                   "write a report folder");
    compare->volume.add_to(c, true);
    c->add_option("--tolerances", compare->tolerances,
                  "adaptive tolerances in voxels, e.g. 0.1,0.25,0.5,1")
        ->delimiter(',');
    c->add_option("--report", compare->report, "report folder")->required();
    c->add_flag("--no-self-intersections", compare->no_self_intersections,
                "skip the self-intersection test");
    c->add_option("--threads", compare->threads, "worker threads (0 = all)");
    c->callback([compare] { run_compare(*compare); });
}

}  // namespace isoray::cli
