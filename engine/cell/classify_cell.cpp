#include "engine/cell/classify_cell.h"

#include "engine/detail/union_find.h"

#include <Eigen/LU>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bit>
#include <cmath>

namespace isoray {
namespace {

constexpr std::array<std::array<int, 2>, 12> build_edge_faces() {
    std::array<std::array<int, 2>, 12> out{};
    std::array<int, 12> n{};
    for (int f = 0; f < 6; ++f)
        for (int e : cube::face_edges(f)) out[e][n[e]++] = f;
    return out;
}
constexpr std::array<std::array<int, 2>, 12> kEdgeFaces = build_edge_faces();

bool is_positive(double t) { return t >= 0.0; }

// Body saddle values below this times max|T| are taken as exactly iso
// (relative; rounding of the evaluation is ~1e-16 of max|T|).
constexpr double kSaddleTieBand = 1e-12;

// The nearest of 0 and the corner values within kSaddleTieBand·max|T| of
// a body saddle's value `v` (relative), or `v` if none is.
double snap_saddle_value(const CellValues& t, double v) {
    double best = v, gap = kSaddleTieBand * value_scale(t);
    const auto consider = [&](double c) {
        if (std::abs(v - c) <= gap) best = c, gap = std::abs(v - c);
    };
    consider(0.0);
    for (double c : t) consider(c);
    return best;
}

// |a7| at or below this times the largest other non-constant monomial
// coefficient counts as a quadratic field in body_critical_points.
constexpr double kNearQuadratic = 1e-30;

// Union–find over the 8 corners.
using CornerSets = detail::SmallUnionFind<8>;

// Asymptotic decider of a face (or slice) with values in cyclic order
// q0, q1, q2, q3, already known to be ambiguous: is the positive pair joined?
bool joins_positive_pair(double q0, double q1, double q2, double q3) {
    const bool first_positive = is_positive(q0);
    const double p = first_positive ? q0 * q2 : q1 * q3;
    const double n = first_positive ? q1 * q3 : q0 * q2;
    return p >= n;
}

bool is_ambiguous(bool s0, bool s1, bool s2, bool s3) {
    return s0 == s2 && s1 == s3 && s0 != s1;
}

// A corner reachable from p inside p's sign set, or -1 (see region_at).
int corner_reaching(const CellValues& t, const Eigen::Vector3d& p) {
    const double u = p.x(), v = p.y(), w = p.z();
    // The slice u = p.x meets the four x-edges; q[i] in cyclic (v, w) order
    // (0,0), (1,0), (1,1), (0,1), each with its edge's (u = 0, u = 1) corners.
    // Same arithmetic as trilinear(), so the sign of p agrees with it.
    constexpr std::array<std::array<int, 2>, 4> kSliceEdge = {
        {{0, 1}, {3, 2}, {7, 6}, {4, 5}}};
    std::array<double, 4> q{};
    for (int i = 0; i < 4; ++i)
        q[i] = lerp(t[kSliceEdge[i][0]], t[kSliceEdge[i][1]], u);
    const double fp = lerp(lerp(q[0], q[1], v), lerp(q[3], q[2], v), w);
    const bool s = is_positive(fp);
    std::array<bool, 4> sq{};
    for (int i = 0; i < 4; ++i) sq[i] = is_positive(q[i]);

    int chosen = -1;
    if (is_ambiguous(sq[0], sq[1], sq[2], sq[3]) &&
        joins_positive_pair(q[0], q[1], q[2], q[3]) != s) {
        // p's sign is the separated one: its two pieces lie in opposite
        // quadrants of the slice hyperbola's asymptotes (v0, w0).
        const double eta = q[0] - q[1] - q[3] + q[2];
        const double v0 = (q[0] - q[3]) / eta, w0 = (q[0] - q[1]) / eta;
        if (sq[0] == s)
            chosen = (v - v0) + (w - w0) < 0.0 ? 0 : 2;
        else
            chosen = (v - v0) - (w - w0) > 0.0 ? 1 : 3;
    } else {
        for (int i = 0; i < 4 && chosen < 0; ++i)
            if (sq[i] == s) chosen = i;
    }
    if (chosen < 0) return -1;
    const int lo = kSliceEdge[chosen][0], hi = kSliceEdge[chosen][1];
    if (is_positive(t[lo]) == s) return lo;
    if (is_positive(t[hi]) == s) return hi;
    return -1;
}

// Two Newton steps on ∇f = 0 from `p` (fewer if the Hessian is singular).
Eigen::Vector3d polish_critical_point(const TrilinearMonomials& m, Eigen::Vector3d p) {
    for (int it = 0; it < 2; ++it) {
        const Eigen::Matrix3d h = trilinear_hessian(m, p);
        const double det = h.determinant();
        if (det == 0.0 || !std::isfinite(det)) break;
        p -= h.inverse() * trilinear_gradient(m, p);
    }
    return p;
}

// Body critical points (classify_cell.h, step 3), polished by Newton on
// ∇f = 0.
int body_critical_points(const TrilinearMonomials& m,
                         std::array<Eigen::Vector3d, 2>& out) {
    const auto& a = m.a;
    int n = 0;
    const double scale = std::max({std::abs(a[1]), std::abs(a[2]), std::abs(a[3]),
                                   std::abs(a[4]), std::abs(a[5]), std::abs(a[6])});
    if (std::abs(a[7]) <= kNearQuadratic * scale) {
        // f is quadratic: ∇f = 0 is linear, H constant with det 2·a4·a5·a6.
        // Nearly so (a7 a rounding residue of corner values that cancel, as
        // at an isovalue 1e-60 above integer data): the second critical
        // point lies ~1/a7 away, far outside, and the formulas below would
        // overflow; the quadratic part's one, polished by Newton on the
        // full field, is the one inside.
        const Eigen::Matrix3d h = trilinear_hessian(m, Eigen::Vector3d::Zero());
        if (a[4] * a[5] * a[6] == 0.0) return 0;
        const Eigen::Vector3d p = -h.inverse() * Eigen::Vector3d(a[1], a[2], a[3]);
        out[n++] = a[7] != 0.0 ? polish_critical_point(m, p) : p;
        return n;
    }
    const double a7 = a[7];
    const double b1 = (a[1] * a7 - a[4] * a[6]) / a7;
    const double b2 = (a[2] * a7 - a[4] * a[5]) / a7;
    const double b3 = (a[3] * a7 - a[5] * a[6]) / a7;
    const double x2 = -b1 * b2 * b3 / (a7 * a7 * a7);
    if (!(x2 > 0.0) || b1 == 0.0 || b2 == 0.0 || b3 == 0.0) return 0;
    const double x = std::sqrt(x2);
    const Eigen::Vector3d shift(-a[5] / a7, -a[6] / a7, -a[4] / a7);
    const Eigen::Vector3d offset(-a7 * x / b1, -a7 * x / b2, -a7 * x / b3);
    for (double sign : {1.0, -1.0}) {
        // The shift point is far away when a7 is small; Newton recovers the
        // digits the subtraction above cancels (f is smooth, H regular here).
        out[n++] = polish_critical_point(m, shift + sign * offset);
    }
    return n;
}

bool is_strictly_inside(const Eigen::Vector3d& p) {
    return p.x() > 0.0 && p.x() < 1.0 && p.y() > 0.0 && p.y() < 1.0 &&
           p.z() > 0.0 && p.z() < 1.0;
}

// Level 3: joins the face-level groups reached by the lobes of each
// qualifying interior saddle. Returns false if a lobe could not be probed.
bool link_through_interior(const CellValues& t, const TrilinearMonomials& m,
                           const ClassifyParams& params, CellTopology& topo,
                           CornerSets& sets) {
    std::array<Eigen::Vector3d, 2> points;
    const int n = body_critical_points(m, points);
    bool resolved = true;
    for (int i = 0; i < n; ++i) {
        BodySaddle& s = topo.body_saddles[topo.body_saddle_count++];
        s.position = points[i];
        s.is_inside = is_strictly_inside(points[i]);
        s.value = trilinear(t, points[i]);
        // A saddle value within rounding of a corner value or of iso is that
        // value: on tie data (values multiples of a quantum) it is then
        // exactly that, as a root of polynomials in the corner values, while
        // the evaluation at the rounded critical point is off by a few ulps
        // of max|T| (second order in the position error, the gradient being
        // 0 there); a nonzero exact difference is far beyond that. Snapped
        // to iso (0) it counts as positive (iso − 0⁺); snapped to a corner
        // value it takes that corner's sign, so an isovalue a hair above a
        // sample value (T = −1e-16 at those corners and at the saddle)
        // classifies the saddle with those corners, as the perturbed cells
        // of the tie placement (iso ± ε) do.
        s.value = snap_saddle_value(t, s.value);
        const Eigen::Matrix3d h = trilinear_hessian(m, points[i]);
        const double det = 2.0 * h(0, 1) * h(1, 2) * h(0, 2);
        s.has_positive_lobes = det > 0.0;
        if (!s.is_inside || det == 0.0) continue;
        const bool positive = s.has_positive_lobes;
        if (positive != is_positive(s.value)) continue;
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
        eig.computeDirect(h);
        const int lobe = positive ? 2 : 0;
        const double lambda = std::abs(eig.eigenvalues()[lobe]);
        const Eigen::Vector3d e = eig.eigenvectors().col(lobe);
        // Along e, f = v + λt²/2 + c3·t³ (c3 from a7·uvw): the segment keeps
        // the lobes' sign while |t| < λ / (2|c3|); also stay inside the cell.
        const double c3 = std::abs(m.a[7] * e.x() * e.y() * e.z());
        const Eigen::Vector3d& p = points[i];
        const double room = std::min({p.x(), 1.0 - p.x(), p.y(), 1.0 - p.y(),
                                      p.z(), 1.0 - p.z()});
        double safe = room;
        if (c3 > 0.0) safe = std::min(safe, lambda / (2.0 * c3));
        const double delta = params.lobe_probe_fraction * safe;
        // Probe the lobes at the saddle's own level v: there they are still
        // separate pieces of {f − v ≷ 0}, each reaching some corner whose T
        // is beyond v, hence of the same sign at iso; at iso the saddle joins
        // them. (Probing at iso instead would see one connected ball.)
        CellValues at_saddle = t;
        for (double& x : at_saddle) x -= s.value;
        const Eigen::Vector3d pa = p + delta * e, pb = p - delta * e;
        if (!(delta > 0.0) ||
            is_positive(trilinear(at_saddle, pa)) != positive ||
            is_positive(trilinear(at_saddle, pb)) != positive) {
            resolved = false;
            continue;
        }
        const int ca = corner_reaching(at_saddle, pa);
        const int cb = corner_reaching(at_saddle, pb);
        if (ca < 0 || cb < 0 || is_positive(t[ca]) != positive ||
            is_positive(t[cb]) != positive) {
            resolved = false;
            continue;
        }
        if (sets.find(ca) == sets.find(cb)) continue;
        sets.unite(ca, cb);
        s.joins = true;
        (positive ? topo.has_positive_interior_link
                  : topo.has_negative_interior_link) = true;
    }
    return resolved;
}

void build_loops(const CellValues& t, CellTopology& topo) {
    // partner[f][e]: the cut edge joined to e by a contour segment on face f.
    std::array<std::array<std::int8_t, 12>, 6> partner{};
    for (int f = 0; f < 6; ++f) {
        partner[f].fill(-1);
        const auto& c = cube::kFaceCorners[f];
        const auto& fe = cube::kFaceEdges[std::size_t(f)];
        std::array<int, 4> cut{};
        int n = 0;
        for (int i = 0; i < 4; ++i)
            if (topo.cut_edges >> fe[i] & 1) cut[n++] = fe[i];
        if (n == 2) {
            partner[f][cut[0]] = std::int8_t(cut[1]);
            partner[f][cut[1]] = std::int8_t(cut[0]);
        } else if (n == 4) {
            // Segments cut off the corners of the separated sign: corner i
            // sits between face edges i − 1 and i.
            const bool cut_off_positive = !(topo.faces_joining_positive >> f & 1);
            for (int i = 0; i < 4; ++i) {
                if (is_positive(t[c[i]]) != cut_off_positive) continue;
                const int e0 = fe[(i + 3) % 4], e1 = fe[i];
                partner[f][e0] = std::int8_t(e1);
                partner[f][e1] = std::int8_t(e0);
            }
        }
    }
    std::uint16_t visited = 0;
    for (int start = 0; start < 12; ++start) {
        if (!(topo.cut_edges >> start & 1) || (visited >> start & 1)) continue;
        const int id = topo.loop_count++;
        CellLoop& loop = topo.loops[id];
        loop.component = topo.edge_component[start];
        int e = start;
        int face = kEdgeFaces[start][0];
        do {
            visited |= std::uint16_t(1u << e);
            topo.edge_loop[e] = std::int8_t(id);
            loop.edges[loop.edge_count] = std::int8_t(e);
            loop.faces[loop.edge_count] = std::int8_t(face);
            ++loop.edge_count;
            e = partner[face][e];
            face = kEdgeFaces[e][0] == face ? kEdgeFaces[e][1] : kEdgeFaces[e][0];
        } while (e != start);
        CellComponent& comp = topo.components[loop.component];
        comp.loops[comp.loop_count++] = std::int8_t(id);
    }
}

// The common corner of three mutually adjacent faces, or -1.
int common_corner(std::uint8_t faces) {
    for (int k = 0; k < 8; ++k) {
        bool all = true;
        for (int f = 0; f < 6; ++f) {
            if (!(faces >> f & 1)) continue;
            const auto& c = cube::kFaceCorners[f];
            all &= std::find(c.begin(), c.end(), k) != c.end();
        }
        if (all) return k;
    }
    return -1;
}

bool has_opposite_pair(std::uint8_t faces) {
    for (int f = 0; f < 6; f += 2)
        if ((faces >> f & 3) == 3) return true;
    return false;
}

// Name from class, face decisions and links (the defining tests of the
// 31 configurations, configuration_table.h).
void name_configuration(CellTopology& topo) {
    const int k = std::popcount(unsigned(topo.sign_case));
    const std::uint8_t joined_pos = topo.faces_joining_positive;
    const std::uint8_t joined_neg = topo.ambiguous_faces & ~joined_pos;
    const int j_pos = std::popcount(unsigned(joined_pos));
    // Faces joining the minority sign's pair (classes with k ≠ 4).
    const int j_min = k < 4 ? j_pos : std::popcount(unsigned(joined_neg));
    const bool link = topo.is_tunnel();
    const char* name = "0";
    bool expected_link = false;
    switch (topo.sign_class) {
        case 0: name = "0"; break;
        case 1: name = "1"; break;
        case 2: name = "2"; break;
        case 3: name = j_min ? "3.2" : "3.1"; break;
        case 4: name = link ? "4.1.2" : "4.1.1"; expected_link = true; break;
        case 5: name = "5"; break;
        case 6:
            name = j_min ? "6.2" : (link ? "6.1.2" : "6.1.1");
            expected_link = !j_min;
            break;
        case 7:
            name = j_min == 0   ? "7.1"
                   : j_min == 1 ? "7.2"
                   : j_min == 2 ? "7.3"
                   : link       ? "7.4.2"
                                : "7.4.1";
            expected_link = j_min == 3;
            break;
        case 8: name = "8"; break;
        case 9: name = "9"; break;
        case 10:
            name = j_pos == 1 ? "10.2" : (link ? "10.1.2" : "10.1.1");
            expected_link = j_pos != 1;
            break;
        case 11: name = "11"; break;
        case 12:
            name = j_pos == 1 ? "12.2" : (link ? "12.1.2" : "12.1.1");
            expected_link = j_pos != 1;
            break;
        case 13: {
            const int j = std::min(j_pos, 6 - j_pos);
            if (j == 3) {
                const int corner = common_corner(joined_pos);
                if (corner < 0) topo.is_unexpected_pattern = true;
                if (corner >= 0 && (topo.sign_case >> corner & 1)) {
                    name = "13.4";
                } else {
                    name = link ? "13.5.2" : "13.5.1";
                    expected_link = true;
                }
            } else {
                name = j == 0 ? "13.1" : j == 1 ? "13.2" : "13.3";
                if (j == 2 && has_opposite_pair(j_pos == 2 ? joined_pos
                                                           : joined_neg))
                    topo.is_unexpected_pattern = true;
            }
            break;
        }
        default: break;
    }
    if (link && !expected_link) topo.is_unexpected_pattern = true;
    topo.configuration = std::uint8_t(configuration_index(name));
}

}  // namespace

std::array<int, 2> edge_faces(int e) { return kEdgeFaces[e]; }

namespace {

// region_at for a point whose trilinear value f_p is already known.
// Two regions (most active cells): one per sign, region 0 holding corner 0
// (regions are numbered by lowest corner). corner_reaching would reach a
// corner of p's sign (a slice value of one sign comes from an edge with a
// corner of that sign) and return its region, so p's sign, by the same
// arithmetic, decides.
int region_at_value(const CellTopology& topology, const CellValues& values,
                    const Eigen::Vector3d& p, double f_p) {
    if (topology.region_count == 2)
        return is_positive(f_p) == is_positive(values[0]) ? 0 : 1;
    const int corner = corner_reaching(values, p);
    return corner < 0 ? -1 : topology.corner_region[corner];
}

// centre_value and centre_region of a classified cell (P6 of
// docs/method.md roots the region tree there). trilinear() at the centre is the mean of T; using it
// (not a separate sum) keeps the centre sign identical to what region_at
// sees.
void set_centre(const CellValues& t, CellTopology& topo) {
    const Eigen::Vector3d centre(0.5, 0.5, 0.5);
    topo.centre_value = trilinear(t, centre);
    topo.centre_region =
        std::int8_t(region_at_value(topo, t, centre, topo.centre_value));
}

}  // namespace

int region_at(const CellTopology& topology, const CellValues& values,
              const Eigen::Vector3d& p) {
    // The value is needed only by the two-region rule.
    return region_at_value(topology, values, p,
                           topology.region_count == 2 ? trilinear(values, p) : 0.0);
}

namespace {

// The full classification (steps 1–8 of the file comment).
CellTopology classify_general(const CellCorners& cell,
                              const ClassifyParams& params) {
    CellTopology topo;
    const CellValues t = relative_values(cell);

    // 1. Vertex signs and classes.
    for (int k = 0; k < 8; ++k)
        if (is_positive(t[k])) topo.sign_case |= std::uint8_t(1u << k);
    const SignCaseClass& cls = sign_case_class(topo.sign_case);
    topo.mc_case = cls.mc_case;
    topo.sign_class = cls.sign_class;

    // 2. Corner groups along uncut edges and across faces.
    CornerSets sets;
    for (int e = 0; e < 12; ++e) {
        const int a = cube::kEdgeCorners[e][0], b = cube::kEdgeCorners[e][1];
        if (is_positive(t[a]) == is_positive(t[b]))
            sets.unite(a, b);
        else
            topo.cut_edges |= std::uint16_t(1u << e);
    }
    for (int f = 0; f < 6; ++f) {
        const auto& c = cube::kFaceCorners[f];
        if (!is_ambiguous(is_positive(t[c[0]]), is_positive(t[c[1]]),
                          is_positive(t[c[2]]), is_positive(t[c[3]])))
            continue;
        topo.ambiguous_faces |= std::uint8_t(1u << f);
        const bool join_pos = joins_positive_pair(t[c[0]], t[c[1]], t[c[2]], t[c[3]]);
        if (join_pos) topo.faces_joining_positive |= std::uint8_t(1u << f);
        // The diagonal pair of the joined sign: (c0, c2) if c0 has it.
        if (is_positive(t[c[0]]) == join_pos)
            sets.unite(c[0], c[2]);
        else
            sets.unite(c[1], c[3]);
    }

    // 3. Interior connections through body saddles. A saddle joins two
    //    face-level groups of its lobes' sign, so where each sign is already
    //    one group (most cells) there is nothing to join: skipped.
    std::array<int, 2> groups{};  // [negative, positive]
    for (int k = 0; k < 8; ++k)
        if (sets.find(k) == k) ++groups[is_positive(t[k])];
    if (groups[0] > 1 || groups[1] > 1) {
        const TrilinearMonomials m = trilinear_monomials(t);
        topo.is_interior_unresolved =
            !link_through_interior(t, m, params, topo, sets);
    }

    // 4. Regions, numbered by lowest corner.
    std::array<std::int8_t, 8> root_region;
    root_region.fill(-1);
    for (int k = 0; k < 8; ++k) {
        const int r = sets.find(k);
        if (root_region[r] < 0) {
            root_region[r] = std::int8_t(topo.region_count++);
            if (is_positive(t[k]))
                topo.positive_region_mask |= std::uint8_t(1u << root_region[r]);
        }
        topo.corner_region[k] = root_region[r];
    }

    // 5. Components: one per (positive, negative) region pair on a cut edge.
    topo.edge_component.fill(-1);
    topo.edge_loop.fill(-1);
    for (int e = 0; e < 12; ++e) {
        if (!(topo.cut_edges >> e & 1)) continue;
        int a = cube::kEdgeCorners[e][0], b = cube::kEdgeCorners[e][1];
        if (!is_positive(t[a])) std::swap(a, b);
        const std::int8_t pr = topo.corner_region[a], nr = topo.corner_region[b];
        int id = -1;
        for (int c = 0; c < topo.component_count; ++c)
            if (topo.components[c].positive_region == pr &&
                topo.components[c].negative_region == nr)
                id = c;
        if (id < 0) {
            id = topo.component_count++;
            topo.components[id].positive_region = pr;
            topo.components[id].negative_region = nr;
        }
        topo.components[id].edge_mask |= std::uint16_t(1u << e);
        topo.edge_component[e] = std::int8_t(id);
    }

    // 6. Boundary loops by walking the face contours.
    build_loops(t, topo);

    // 7. The centre and its region.
    set_centre(t, topo);

    // 8. Configuration name.
    name_configuration(topo);
    return topo;
}

// Sign cases whose topology the signs alone decide: no ambiguous face and
// each sign one edge-connected group (so no face or interior test applies).
// For them everything but the centre value and its region is the same for
// every cell of the case: classified once, on a ±1 cell.
struct SignTemplate {
    bool valid = false;
    CellTopology topology;
};

const std::array<SignTemplate, 256>& sign_templates() {
    static const std::array<SignTemplate, 256> table = [] {
        std::array<SignTemplate, 256> out{};
        for (int sc = 0; sc < 256; ++sc) {
            CellCorners c;
            for (int k = 0; k < 8; ++k) c.value[k] = ((sc >> k) & 1) ? 1.0 : -1.0;
            c.isovalue = 0.0;
            // Edge-connected groups of equal sign (the interior test could
            // still merge groups; only cases with one group per sign and no
            // ambiguous face qualify, whatever the values).
            CornerSets sets;
            for (int e = 0; e < 12; ++e) {
                const int a = cube::kEdgeCorners[e][0], b = cube::kEdgeCorners[e][1];
                if (((sc >> a) & 1) == ((sc >> b) & 1)) sets.unite(a, b);
            }
            int groups = 0;
            for (int k = 0; k < 8; ++k) groups += sets.find(k) == k;
            const int signs = (sc == 0 || sc == 255) ? 1 : 2;
            CellTopology topo = classify_general(c, {});
            if (groups != signs || topo.ambiguous_faces != 0) continue;
            out[sc] = {true, topo};
        }
        return out;
    }();
    return table;
}

}  // namespace

bool sign_determines_topology(cube::SignCase sign_case) {
    return sign_templates()[sign_case].valid;
}

void classify_cell(const CellCorners& cell, CellTopology& out,
                   const ClassifyParams& params) {
    const CellValues t = relative_values(cell);
    unsigned sign_case = 0;
    for (int k = 0; k < 8; ++k) sign_case |= unsigned(is_positive(t[k])) << k;
    const SignTemplate& known = sign_templates()[sign_case];
    if (!known.valid) {
        out = classify_general(cell, params);
        return;
    }
    out = known.topology;
    set_centre(t, out);
}

CellTopology classify_cell(const CellCorners& cell,
                           const ClassifyParams& params) {
    CellTopology topo;
    classify_cell(cell, topo, params);
    return topo;
}

}  // namespace isoray
