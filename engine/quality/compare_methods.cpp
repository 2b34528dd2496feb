#include "engine/quality/compare_methods.h"
#include "engine/detail/stopwatch.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>

#include "engine/io/atomic_file.h"
#include "engine/exceptions.h"
#include "engine/extract.h"
#include "engine/quality/plot_report.h"
#include "engine/io/write_mesh.h"

namespace isoray {

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

using detail::seconds_since;

json to_json(const Summary& s) {
    return {{"count", s.count}, {"min", s.min},       {"p1", s.p1},
            {"p5", s.p5},       {"median", s.median}, {"mean", s.mean},
            {"max", s.max}};
}

json to_json(const DistanceStats& d) {
    return {{"samples", d.samples}, {"failed", d.failed}, {"max", d.max},
            {"p99", d.p99},         {"rms", d.rms},
            {"mean", d.mean}};
}

json to_json(const AccuracyReport& a) {
    return {{"reference", a.reference},
            {"exact_distance", a.exact_distance},
            {"vertex", to_json(a.vertex)},
            {"mesh_to_surface", to_json(a.mesh_to_surface)},
            {"surface_to_mesh", to_json(a.surface_to_mesh)},
            {"two_sided", to_json(a.two_sided)},
            {"normal_deviation_deg", to_json(a.normal_deviation_deg)},
            {"flipped_faces", a.flipped_faces}};
}

json to_json_object(const QualityReport& q) {
    const TopologyReport& t = q.topology;
    const ShapeReport& s = q.shape;
    json j;
    j["length_unit"] = "voxel";
    j["voxel_world"] = q.voxel_world;
    j["topology"] = {
        {"vertices", t.vertices},
        {"referenced_vertices", t.referenced_vertices},
        {"isolated_vertices", t.isolated_vertices},
        {"faces", t.faces},
        {"triangles", t.triangles},
        {"quads", t.quads},
        {"edges", t.edges},
        {"boundary_edges", t.boundary_edges},
        {"boundary_loops", t.boundary_loops},
        {"non_manifold_edges", t.non_manifold_edges},
        {"inconsistently_oriented_edges", t.inconsistently_oriented_edges},
        {"non_manifold_vertices", t.non_manifold_vertices},
        {"components", t.components},
        {"euler_characteristic", t.euler_characteristic},
        {"genus", t.genus ? json(*t.genus) : json(nullptr)},
        {"repeated_index_faces", t.repeated_index_faces},
        {"zero_area_faces", t.zero_area_faces},
        {"duplicate_faces", t.duplicate_faces},
        {"coincident_vertices", t.coincident_vertices},
        {"area_world", t.area_world},
        {"is_closed", t.is_closed},
        {"is_oriented_two_manifold", t.is_oriented_two_manifold}};
    j["shape"] = {
        {"triangles", s.triangles},
        {"min_angle_deg", to_json(s.min_angle_deg)},
        {"max_angle_deg", to_json(s.max_angle_deg)},
        {"percent_min_angle_below_1", s.percent_min_angle_below_1},
        {"percent_min_angle_below_10", s.percent_min_angle_below_10},
        {"percent_min_angle_below_20", s.percent_min_angle_below_20},
        {"percent_min_angle_below_30", s.percent_min_angle_below_30},
        {"mean_ratio", to_json(s.mean_ratio)},
        {"radius_ratio", to_json(s.radius_ratio)},
        {"valence_histogram", s.valence_histogram},
        {"min_angle_histogram_1deg", s.min_angle_histogram},
        {"edge_length_voxels", to_json(s.edge_length_voxels)}};
    j["accuracy"] = json::object();
    if (q.trilinear) j["accuracy"]["trilinear"] = to_json(*q.trilinear);
    if (q.analytic) j["accuracy"]["analytic"] = to_json(*q.analytic);
    const SelfIntersectionReport& x = q.self_intersections;
    j["self_intersections"] = {{"checked", x.checked},
                               {"intersecting_face_pairs", x.intersecting_face_pairs},
                               {"faces_involved", x.faces_involved},
                               {"candidate_pairs", x.candidate_pairs}};
    j["seconds"] = {{"topology", q.timings.topology_seconds},
                    {"shape", q.timings.shape_seconds},
                    {"accuracy", q.timings.accuracy_seconds},
                    {"self_intersections", q.timings.self_intersection_seconds}};
    return j;
}

// The accuracy shown in tables and plots: analytic when available.
const AccuracyReport* headline_accuracy(const QualityReport& q) {
    if (q.analytic) return &*q.analytic;
    if (q.trilinear) return &*q.trilinear;
    return nullptr;
}

std::string fmt(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

void write_text(const std::filesystem::path& path, const std::string& text) {
    write_file_atomically(path, [&](const std::filesystem::path& tmp) {
        std::ofstream f(tmp, std::ios::binary);
        f << text;
        return bool(f.flush());
    });
}

}  // namespace

std::vector<MethodSpec> standard_methods() {
    std::vector<MethodSpec> m;
    m.push_back({"mc", "mc", std::nullopt,
                 [](const VolumeView& v, double iso, ExecutionPolicy policy) {
                     return extract(v, {.isovalue = iso,
                                        .method = Method::MarchingCubes,
                                        .policy = policy})
                         .mesh;
                 }});
    for (const auto& [name, placement] :
         {std::pair{"dual-projected", PlacementMode::Projected},
          std::pair{"dual-diagonal", PlacementMode::Diagonal}}) {
        const PlacementMode mode = placement;
        m.push_back({name, "dual", std::nullopt,
                     [mode](const VolumeView& v, double iso,
                            ExecutionPolicy policy) {
                         return extract(v, {.isovalue = iso,
                                            .method = Method::Dual,
                                            .placement = mode,
                                            .policy = policy})
                             .mesh;
                     }});
    }
    return m;
}

std::vector<MethodSpec> adaptive_methods(const std::vector<double>& tolerances) {
    std::vector<MethodSpec> m;
    for (double tol : tolerances) {
        if (!(tol >= 0) || !std::isfinite(tol))
            throw InvalidInput("compare: adaptive tolerances must be finite "
                               "numbers of voxels >= 0");
        std::ostringstream name;
        name << "adaptive-" << tol;
        m.push_back({name.str(), "adaptive", tol,
                     [tol](const VolumeView& v, double iso,
                           ExecutionPolicy policy) {
                         return extract(v, {.isovalue = iso,
                                            .method = Method::Adaptive,
                                            .tolerance = tol,
                                            .policy = policy})
                             .mesh;
                     }});
    }
    return m;
}

ComparisonReport compare_methods(const VolumeView& volume,
                                 const std::vector<MethodSpec>& methods,
                                 const CompareParams& params) {
    if (!std::isfinite(params.isovalue))
        throw InvalidInput("compare: the isovalue must be finite");
    if (volume.dims().minCoeff() < 2)
        throw InvalidInput("compare: the volume needs >= 2 samples per axis");
    const auto progress = [&](const std::string& s) {
        if (params.progress) params.progress(s);
    };
    ComparisonReport r;
    r.geometry = volume.geometry;
    r.isovalue = params.isovalue;
    r.requested_tolerances = params.tolerances;

    const std::size_t n = methods.size();
    for (std::size_t i = 0; i < n; ++i) {
        const MethodSpec& m = methods[i];
        const std::string tag =
            "[" + std::to_string(i + 1) + "/" + std::to_string(n) + "] " + m.name;
        MethodOutcome o;
        o.name = m.name;
        o.family = m.family;
        o.tolerance = m.tolerance;
        // 1. Extract (a failure is recorded, the other methods still run).
        progress(tag + ": extracting");
        const auto t0 = Clock::now();
        try {
            o.mesh = m.extract(volume, params.isovalue, params.policy);
            o.ok = true;
        } catch (const std::exception& e) {
            o.error = e.what();
            r.notes.push_back(m.name + ": extraction failed: " + o.error);
            progress(tag + ": FAILED: " + o.error);
        }
        o.extract_seconds = seconds_since(t0);
        // 2. Score.
        if (o.ok) {
            progress(tag + ": scoring " + std::to_string(o.mesh.face_count()) +
                     " faces");
            const auto t1 = Clock::now();
            o.quality = score_quality(
                o.mesh, {.volume = volume,
                         .isovalue = params.isovalue,
                         .field = params.field,
                         .check_self_intersections = params.check_self_intersections,
                         .policy = params.policy});
            o.score_seconds = seconds_since(t1);
            progress(tag + ": done (" + fmt(o.extract_seconds, 3) + " s extract, " +
                     fmt(o.score_seconds, 3) + " s score)");
        }
        r.methods.push_back(std::move(o));
    }
    return r;
}

std::string quality_report_json(const QualityReport& report) {
    return to_json_object(report).dump(2) + "\n";
}

std::string comparison_report_json(const ComparisonReport& r) {
    json j;
    j["input"] = r.source;
    const VolumeGeometry& g = r.geometry;
    j["dims"] = {g.dims.x(), g.dims.y(), g.dims.z()};
    j["spacing_world"] = {g.spacing_world.x(), g.spacing_world.y(),
                          g.spacing_world.z()};
    j["origin_world"] = {g.origin_world.x(), g.origin_world.y(),
                         g.origin_world.z()};
    j["isovalue"] = r.isovalue;
    j["adaptive"] = {{"tolerances", r.requested_tolerances}};
    j["notes"] = r.notes;
    j["methods"] = json::array();
    for (const MethodOutcome& m : r.methods) {
        json e;
        e["name"] = m.name;
        e["family"] = m.family;
        e["tolerance_voxels"] = m.tolerance ? json(*m.tolerance) : json(nullptr);
        e["ok"] = m.ok;
        if (!m.ok) e["error"] = m.error;
        e["seconds"] = {{"extract", m.extract_seconds}, {"score", m.score_seconds}};
        if (m.ok) {
            e["mesh_file"] = m.name + ".ply";
            e["quality"] = to_json_object(m.quality);
        }
        j["methods"].push_back(std::move(e));
    }
    return j.dump(2) + "\n";
}

std::string comparison_report_markdown(const ComparisonReport& r) {
    std::ostringstream s;
    const VolumeGeometry& g = r.geometry;
    s << "# isoray compare: " << r.source << "\n\n"
      << "Volume " << g.dims.x() << " × " << g.dims.y() << " × " << g.dims.z()
      << ", isovalue " << r.isovalue << ". Distances in voxels (smallest "
      << "spacing); triangles count quads split by the better diagonal.\n\n";
    std::string reference = "trilinear";
    for (const MethodOutcome& m : r.methods)
        if (m.ok && m.quality.analytic) reference = m.quality.analytic->reference;
    s << "| method | triangles | vertices | min angle | % <10° | % <20° | mean "
         "min angle | mean ratio | max / RMS dist | non-manifold e / v | "
         "boundary edges | components | χ | self-int. | extract s |\n"
      << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
         "---:|\n";
    for (const MethodOutcome& m : r.methods) {
        if (!m.ok) {
            s << "| " << m.name << " | failed: " << m.error
              << " | | | | | | | | | | | | | |\n";
            continue;
        }
        const QualityReport& q = m.quality;
        const AccuracyReport* a = headline_accuracy(q);
        s << "| " << m.name << " | " << q.shape.triangles << " | "
          << q.topology.referenced_vertices << " | "
          << fmt(q.shape.min_angle_deg.min, 2) << "° | "
          << fmt(q.shape.percent_min_angle_below_10, 2) << " | "
          << fmt(q.shape.percent_min_angle_below_20, 2) << " | "
          << fmt(q.shape.min_angle_deg.mean, 2) << "° | "
          << fmt(q.shape.mean_ratio.mean, 3) << " | "
          << (a ? fmt(a->two_sided.max, 4) + " / " + fmt(a->two_sided.rms, 4)
                : std::string("–"))
          << " | " << q.topology.non_manifold_edges << " / "
          << q.topology.non_manifold_vertices << " | "
          << q.topology.boundary_edges << " | " << q.topology.components
          << " | " << q.topology.euler_characteristic << " | "
          << (q.self_intersections.checked
                  ? std::to_string(q.self_intersections.intersecting_face_pairs)
                  : std::string("–"))
          << " | " << fmt(m.extract_seconds, 3) << " |\n";
    }
    s << "\nDistance reference: " << reference
      << " (two-sided: face samples → surface and surface samples → mesh).\n";
    if (!r.notes.empty()) {
        s << "\nNotes:\n";
        for (const std::string& n : r.notes) s << "- " << n << "\n";
    }
    s << "\nPlots: min_angle_histogram.png, valence_histogram.png, "
         "error_vs_triangles.png. Every metric: report.json.\n";
    return s.str();
}

std::vector<std::filesystem::path> write_comparison_report(
    const ComparisonReport& r, const std::filesystem::path& dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
        throw IoError("cannot create report folder " + dir.string() +
                      (ec ? ": " + ec.message() : std::string()));
    std::vector<fs::path> written;

    // 1. Meshes.
    for (const MethodOutcome& m : r.methods) {
        if (!m.ok) continue;
        const fs::path p = dir / (m.name + ".ply");
        write_mesh(m.mesh, p);
        written.push_back(p);
    }

    // 2. Plots.
    PlotSpec angles{.title = "Minimum angle per triangle",
                    .x_label = "minimum angle (degrees, 1° bins)",
                    .y_label = "% of triangles",
                    .series = {},
                    .note = {}};
    PlotSpec valence{.title = "Vertex valence",
                     .x_label = "valence (distinct edge neighbours)",
                     .y_label = "% of vertices",
                     .series = {},
                     .note = {}};
    PlotSpec error{.title = "Error versus triangle count",
                   .x_label = "triangles",
                   .y_label = "RMS two-sided distance (voxels)",
                   .series = {},
                   .log_x = true,
                   .note = {}};
    std::vector<PlotSeries> adaptive_series;
    for (const MethodOutcome& m : r.methods) {
        if (!m.ok) continue;
        const ShapeReport& s = m.quality.shape;
        std::vector<double> edges, pct;
        for (std::size_t b = 0; b <= s.min_angle_histogram.size(); ++b)
            edges.push_back(double(b));
        for (std::size_t c : s.min_angle_histogram)
            pct.push_back(s.triangles ? 100.0 * double(c) / double(s.triangles)
                                      : 0.0);
        angles.series.push_back(histogram_steps(m.name, edges, pct));

        PlotSeries v{.label = m.name, .x = {}, .y = {}, .line = true, .points = true};
        std::size_t total = 0;
        for (std::size_t c : s.valence_histogram) total += c;
        for (std::size_t k = 0; k < s.valence_histogram.size(); ++k) {
            v.x.push_back(double(k));
            v.y.push_back(total ? 100.0 * double(s.valence_histogram[k]) /
                                      double(total)
                                : 0.0);
        }
        valence.series.push_back(std::move(v));

        const AccuracyReport* a = headline_accuracy(m.quality);
        if (!a || s.triangles == 0) continue;
        if (m.family == "adaptive") {
            if (adaptive_series.empty())
                adaptive_series.push_back(
                    {.label = "adaptive", .x = {}, .y = {}, .line = true, .points = true});
            adaptive_series[0].x.push_back(double(s.triangles));
            adaptive_series[0].y.push_back(a->two_sided.rms);
        } else {
            error.series.push_back({.label = m.name,
                                    .x = {double(s.triangles)},
                                    .y = {a->two_sided.rms},
                                    .line = false,
                                    .points = true});
        }
    }
    for (PlotSeries& s : adaptive_series) error.series.push_back(std::move(s));
    for (const auto& [spec, name] :
         {std::pair{&angles, "min_angle_histogram.png"},
          std::pair{&valence, "valence_histogram.png"},
          std::pair{&error, "error_vs_triangles.png"}}) {
        const fs::path p = dir / name;
        write_plot_png(*spec, p);
        written.push_back(p);
    }

    // 3. Reports last, so that they only name files that exist.
    write_text(dir / "report.json", comparison_report_json(r));
    written.push_back(dir / "report.json");
    write_text(dir / "report.md", comparison_report_markdown(r));
    written.push_back(dir / "report.md");
    return written;
}

}  // namespace isoray
