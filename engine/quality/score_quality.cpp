#include "engine/quality/score_quality.h"

#include "engine/quality/detail/scoring.h"

namespace isoray {

using namespace detail;

namespace {

void validate(const IndexedMesh& m, const QualityParams& p) {
    const std::size_t nv = m.points_world.size();
    if (nv > std::numeric_limits<std::uint32_t>::max())
        throw InvalidInput("score: more than 2^32 - 1 vertices");
    for (const Vector3d& x : m.points_world)
        if (!x.allFinite())
            throw InvalidInput("score: mesh has a non-finite vertex position");
    for_each_face(m, [&](std::uint32_t f, std::span<const std::uint32_t> idx) {
        for (std::uint32_t v : idx)
            if (v >= nv)
                throw InvalidInput("score: face " + std::to_string(f) +
                                   " references vertex " + std::to_string(v) +
                                   " of " + std::to_string(nv));
    });
    if (!std::isfinite(p.isovalue))
        throw InvalidInput("score: the isovalue must be finite");
    if (p.voxel_world && !(std::isfinite(*p.voxel_world) && *p.voxel_world > 0))
        throw InvalidInput("score: voxel size must be finite and > 0");
    if (p.volume) {
        if (p.volume->data == nullptr)
            throw InvalidInput("score: reference volume has no data");
        const Eigen::Vector3i& d = p.volume->dims();
        if (d.minCoeff() < 2)
            throw InvalidInput(
                "score: reference volume needs >= 2 samples per axis");
    }
    if (p.field && !p.field->value)
        throw InvalidInput("score: analytic field has no function");
}

}  // namespace

Summary summarize(std::vector<double>& values) {
    Summary s;
    s.count = values.size();
    if (values.empty()) return s;
    std::sort(values.begin(), values.end());
    const auto rank = [&](double pct) {
        const double r = std::ceil(pct / 100.0 * double(values.size()));
        const std::size_t i = std::size_t(std::max(r, 1.0)) - 1;
        return values[std::min(i, values.size() - 1)];
    };
    s.min = values.front();
    s.max = values.back();
    s.p1 = rank(1.0);
    s.p5 = rank(5.0);
    s.median = rank(50.0);
    s.mean = std::accumulate(values.begin(), values.end(), 0.0) /
             double(values.size());
    return s;
}

std::optional<AnalyticField> analytic_field_for(std::string_view spec) {
    if (!is_generator_spec(spec)) return std::nullopt;
    const std::string s(spec);
    const std::string name = s.substr(4, s.find(':', 4) - 4);
    if (name == "random") return std::nullopt;
    // Fails early (InvalidInput) for an unknown generator.
    (void)generator_field(s, Vector3d::Zero());
    AnalyticField f;
    f.value = [s](const Vector3d& p) { return generator_field(s, p); };
    f.is_exact_sdf = (name == "sphere" || name == "torus");
    f.name = s;
    return f;
}

QualityReport score_quality(const IndexedMesh& mesh,
                            const QualityParams& params) {
    validate(mesh, params);
    QualityReport r;
    if (params.volume)
        r.voxel_world = params.volume->geometry.spacing_world.minCoeff();
    else if (params.voxel_world)
        r.voxel_world = *params.voxel_world;

    // 1. Topology and counts.
    auto t0 = Clock::now();
    std::vector<EdgeRecord> edges;
    r.topology = score_topology(mesh, params.policy, &edges);
    r.timings.topology_seconds = seconds_since(t0);

    // 2. Triangle shape (quads split by the better diagonal).
    t0 = Clock::now();
    const TriangleSoup soup = triangulate(mesh);
    r.shape = score_shape(mesh, soup, edges, r.voxel_world, params.policy);
    r.timings.shape_seconds = seconds_since(t0);

    // 3. Accuracy against the trilinear surface and the analytic field.
    t0 = Clock::now();
    score_references(mesh, soup, params, r);
    r.timings.accuracy_seconds = seconds_since(t0);

    // 4. Self-intersections.
    t0 = Clock::now();
    if (params.check_self_intersections)
        r.self_intersections = score_self_intersections(mesh, soup);
    r.timings.self_intersection_seconds = seconds_since(t0);
    return r;
}

}  // namespace isoray
