#include "engine/baselines/marching_cubes_table.h"

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace isoray {
namespace {

using Vec3i = std::array<int, 3>;

// Positions are kept doubled so that edge midpoints stay integral: a corner
// sits at 2·offset, an edge midpoint at the sum of its corners' offsets.
Vec3i corner_pos2(int c) {
    const auto& o = cube::kCornerOffset[c];
    return {2 * o[0], 2 * o[1], 2 * o[2]};
}

Vec3i edge_mid2(int e) {
    const auto& a = cube::kCornerOffset[cube::kEdgeCorners[e][0]];
    const auto& b = cube::kCornerOffset[cube::kEdgeCorners[e][1]];
    return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}

Vec3i sub(const Vec3i& a, const Vec3i& b) {
    return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}

Vec3i cross(const Vec3i& a, const Vec3i& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0]};
}

int dot(const Vec3i& a, const Vec3i& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

Vec3i face_outward_normal(int f) {
    Vec3i n{0, 0, 0};
    n[f / 2] = (f % 2 == 1) ? 1 : -1;
    return n;
}

// Bit f set iff edge e lies on face f.
std::array<std::uint8_t, 12> make_edge_faces() {
    std::array<std::uint8_t, 12> faces{};
    for (int f = 0; f < 6; ++f)
        for (int e : cube::face_edges(f))
            faces[e] = std::uint8_t(faces[e] | (1u << f));
    return faces;
}

bool is_positive(cube::SignCase c, int corner) {
    return ((c >> corner) & 1u) != 0;
}

struct Segment {
    int from = -1;
    int to = -1;
};

// Orients the segment {a, b} on face f so that, seen from outside the cell,
// the positive corner p lies on its right.
Segment oriented(int f, int a, int b, int p) {
    const Vec3i pa = edge_mid2(a);
    const Vec3i d = sub(edge_mid2(b), pa);
    const int side =
        dot(cross(d, sub(corner_pos2(p), pa)), face_outward_normal(f));
    if (side == 0)
        throw std::logic_error("marching cubes table: corner on segment");
    return side < 0 ? Segment{a, b} : Segment{b, a};
}

// Step 1 and 2 of the header: the oriented boundary segments of case c.
std::vector<Segment> face_segments(cube::SignCase c) {
    std::vector<Segment> segments;
    for (int f = 0; f < 6; ++f) {
        const auto& fc = cube::kFaceCorners[f];
        const auto fe = cube::face_edges(f);
        std::vector<int> cut;
        int some_positive = -1;
        for (int i = 0; i < 4; ++i) {
            if (is_positive(c, fc[i]) != is_positive(c, fc[(i + 1) % 4]))
                cut.push_back(fe[i]);
            if (is_positive(c, fc[i])) some_positive = fc[i];
        }
        if (cut.size() == 2) {
            segments.push_back(oriented(f, cut[0], cut[1], some_positive));
        } else if (cut.size() == 4) {
            // Positive corners are separated: cut off each positive corner
            // by joining the two face edges that meet at it.
            for (int i = 0; i < 4; ++i)
                if (is_positive(c, fc[i]))
                    segments.push_back(
                        oriented(f, fe[(i + 3) % 4], fe[i], fc[i]));
        }
    }
    return segments;
}

// Loop positions i and j may be joined by a diagonal: their cut edges share
// no face, so the diagonal does not lie in a cell face.
bool diagonal_allowed(const std::vector<int>& loop, int i, int j,
                      const std::array<std::uint8_t, 12>& edge_faces) {
    return (edge_faces[loop[i]] & edge_faces[loop[j]]) == 0;
}

// Step 4 of the header: a fan from the first apex whose diagonals are all
// allowed; empty if there is none.
std::optional<std::vector<std::array<int, 3>>> triangulate(
    const std::vector<int>& loop,
    const std::array<std::uint8_t, 12>& edge_faces) {
    const int n = int(loop.size());
    for (int apex = 0; apex < n; ++apex) {
        bool ok = true;
        for (int j = 2; j + 1 < n && ok; ++j)
            ok = diagonal_allowed(loop, apex, (apex + j) % n, edge_faces);
        if (!ok) continue;
        std::vector<std::array<int, 3>> tris;
        for (int j = 1; j + 1 < n; ++j)
            tris.push_back(
                {loop[apex], loop[(apex + j) % n], loop[(apex + j + 1) % n]});
        return tris;
    }
    return std::nullopt;
}

[[noreturn]] void fail(cube::SignCase c, const std::string& what) {
    throw std::logic_error("marching cubes table, case " + std::to_string(c) +
                           ": " + what);
}

McCase build_case(cube::SignCase c,
                  const std::array<std::uint8_t, 12>& edge_faces) {
    McCase out;
    for (int e = 0; e < 12; ++e)
        if (is_positive(c, cube::kEdgeCorners[e][0]) !=
            is_positive(c, cube::kEdgeCorners[e][1]))
            out.cut_edges = std::uint16_t(out.cut_edges | (1u << e));

    // 3. Chain the segments: each cut edge must start and end one segment.
    std::array<int, 12> next;
    next.fill(-1);
    std::array<int, 12> in_degree{};
    for (const Segment& s : face_segments(c)) {
        if (next[s.from] != -1) fail(c, "edge starts two segments");
        next[s.from] = s.to;
        ++in_degree[s.to];
    }
    for (int e = 0; e < 12; ++e) {
        const bool cut = ((out.cut_edges >> e) & 1u) != 0;
        if (cut != (next[e] != -1) || in_degree[e] != (cut ? 1 : 0))
            fail(c, "segments do not close into loops");
    }

    std::array<bool, 12> visited{};
    int n_edges = 0;
    for (int start = 0; start < 12; ++start) {
        if (next[start] == -1 || visited[start]) continue;
        if (out.n_loops == kMcMaxLoops) fail(c, "more than kMcMaxLoops");
        std::vector<int> loop;
        for (int e = start; !visited[e]; e = next[e]) {
            visited[e] = true;
            loop.push_back(e);
        }
        out.loop_begin[out.n_loops] = std::uint8_t(n_edges);
        for (int e : loop) out.loop_edges[n_edges++] = std::int8_t(e);
        ++out.n_loops;

        // 4. Triangulate.
        const auto tris = triangulate(loop, edge_faces);
        if (!tris) fail(c, "no fan of the loop is chord-free");
        for (const auto& t : *tris) {
            if (out.n_triangles == kMcMaxTriangles)
                fail(c, "more than kMcMaxTriangles");
            out.triangles[out.n_triangles++] = {
                std::int8_t(t[0]), std::int8_t(t[1]), std::int8_t(t[2])};
        }
    }
    for (int l = out.n_loops; l <= kMcMaxLoops; ++l)
        out.loop_begin[l] = std::uint8_t(n_edges);
    for (int e = n_edges; e < 12; ++e) out.loop_edges[e] = -1;
    for (int t = out.n_triangles; t < kMcMaxTriangles; ++t)
        out.triangles[t] = {-1, -1, -1};
    return out;
}

std::array<McCase, 256> build_table() {
    const auto edge_faces = make_edge_faces();
    std::array<McCase, 256> table;
    int most_triangles = 0;
    for (int c = 0; c < 256; ++c) {
        table[c] = build_case(cube::SignCase(c), edge_faces);
        most_triangles = std::max(most_triangles, int(table[c].n_triangles));
    }
    if (most_triangles != kMcMaxTriangles)
        throw std::logic_error(
            "marching cubes table: kMcMaxTriangles is not tight, the "
            "largest case has " +
            std::to_string(most_triangles));
    return table;
}

}  // namespace

const std::array<McCase, 256>& marching_cubes_table() {
    static const std::array<McCase, 256> table = build_table();
    return table;
}

}  // namespace isoray
