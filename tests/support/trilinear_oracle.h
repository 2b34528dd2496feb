#pragma once
//! \file
//! \brief Brute-force reference for the topology of the trilinear
//! isosurface inside one cell: sample the field on an (n+1)³ sub-lattice,
//! label each sign class's 6-connected components, report the regions,
//! which corners they hold, and which regions touch (= the components).
//!
//! Independent of the code under test: it shares only the corner numbering
//! of engine/cell/cube.h, evaluates the field from its own formula and finds
//! critical points with its own Newton search. A finite lattice cannot
//! decide cells whose face or body saddle values lie within `band`·max|T| of
//! iso (the necks there are thinner than the spacing), so those are reported
//! as skipped rather than guessed.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/cell/cube.h"

namespace isoray::oracle {

struct OracleParams {
    int n = 64;          //!< lattice cells per axis (n+1 samples)
    double band = 1e-2;  //!< skip band, relative to max|T|
};

struct OracleResult {
    bool is_skipped = false;    //!< a saddle value lies within the band
    bool is_artefact = false;   //!< a lattice region holds no corner
    int positive_regions = 0;
    int negative_regions = 0;
    //! Region label per corner; labels are renumbered by lowest corner.
    std::array<int, 8> corner_region{};
    //! adjacent[a] bit b: regions a and b touch (one component between them).
    std::array<std::uint16_t, 16> adjacent{};
    int component_count = 0;
    int centre_region = -1;  //!< label of the centre sample (n even)
};

//! Reusable scratch so that many cells can be checked without reallocating.
//!
//! Along each lattice row (fixed v, w) the field is linear in u, so a row
//! holds at most two runs of equal sign; the boundary index is found by
//! bisection on the per-sample sign, which is exactly what a per-sample
//! flood fill would see. Runs of equal sign in 6-adjacent rows whose
//! u-intervals overlap are joined (union–find): O(n²) per cell instead of
//! O(n³), which makes hundreds of thousands of cells affordable.
class TrilinearOracle {
public:
    explicit TrilinearOracle(const OracleParams& params = {})
        : params_(params), side_(params.n + 1) {
        const std::size_t rows = std::size_t(side_) * side_;
        row_first_.resize(rows);
        row_count_.resize(rows);
        runs_.reserve(2 * rows);
        parent_.reserve(2 * rows);
    }

    //! T are the corner values minus iso, in cube.h corner order.
    OracleResult run(const std::array<double, 8>& t) {
        OracleResult r;
        double scale = 0.0;
        for (double x : t) scale = std::max(scale, std::abs(x));
        if (scale == 0.0) scale = 1.0;
        r.is_skipped = near_degenerate(t, params_.band * scale);
        if (r.is_skipped) return r;

        const int n = params_.n;
        runs_.clear();
        parent_.clear();
        for (int k = 0; k <= n; ++k) {
            const double w = double(k) / n;
            for (int j = 0; j <= n; ++j) {
                const double v = double(j) / n;
                // Values on the x = 0 and x = 1 faces at (v, w).
                const double a = mix(mix(t[0], t[3], v), mix(t[4], t[7], v), w);
                const double b = mix(mix(t[1], t[2], v), mix(t[5], t[6], v), w);
                const auto positive = [&](int i) { return mix(a, b, double(i) / n) >= 0.0; };
                const int row = k * side_ + j;
                row_first_[row] = int(runs_.size());
                const bool s0 = positive(0), s1 = positive(n);
                if (s0 == s1) {
                    add_run(s0, 0, n);
                } else {
                    int lo = 0, hi = n;  // positive(lo) == s0, positive(hi) != s0
                    while (hi - lo > 1) {
                        const int mid = (lo + hi) / 2;
                        (positive(mid) == s0 ? lo : hi) = mid;
                    }
                    add_run(s0, 0, lo);
                    add_run(s1, hi, n);
                }
                row_count_[row] = int(runs_.size()) - row_first_[row];
            }
        }
        // Join equal-sign overlapping runs of adjacent rows; collect the
        // opposite-sign contacts for the adjacency pass below.
        contacts_.clear();
        for (int k = 0; k <= n; ++k)
            for (int j = 0; j <= n; ++j) {
                const int row = k * side_ + j;
                if (row_count_[row] == 2) contacts_.push_back({row_first_[row], row_first_[row] + 1});
                if (j < n) connect_rows(row, row + 1);
                if (k < n) connect_rows(row, row + side_);
            }
        // Corner labels, renumbered by lowest corner.
        std::array<int, 8> corner_root{};
        int next = 0;
        roots_.clear();
        for (int c = 0; c < 8; ++c) {
            const auto& o = cube::kCornerOffset[c];
            const int root = find(run_at(o[0] * n, o[1] * n, o[2] * n));
            corner_root[c] = root;
            int id = -1;
            for (int q = 0; q < int(roots_.size()); ++q)
                if (roots_[q] == root) id = q;
            if (id < 0) {
                id = next++;
                roots_.push_back(root);
                (runs_[root].positive ? r.positive_regions : r.negative_regions)++;
            }
            r.corner_region[c] = id;
        }
        // Every lattice region must hold a corner (P5 (i) of docs/method.md).
        for (int x = 0; x < int(runs_.size()); ++x)
            if (std::find(roots_.begin(), roots_.end(), find(x)) == roots_.end()) {
                r.is_artefact = true;
                return r;
            }
        const auto label = [&](int run) {
            const int root = find(run);
            for (int q = 0; q < int(roots_.size()); ++q)
                if (roots_[q] == root) return q;
            return -1;
        };
        for (const auto& [x, y] : contacts_) touch(r, label(x), label(y));
        for (int a = 0; a < 16; ++a)
            for (int b = a + 1; b < 16; ++b) r.component_count += r.adjacent[a] >> b & 1;
        if (n % 2 == 0) r.centre_region = label(run_at(n / 2, n / 2, n / 2));
        return r;
    }

    //! Region label (as in corner_region) at the lattice sample nearest to
    //! cell-local p, after a run() that was neither skipped nor an artefact.
    int region_near(double u, double v, double w) {
        const int n = params_.n;
        const auto at = [&](double x) { return std::clamp(int(std::lround(x * n)), 0, n); };
        const int root = find(run_at(at(u), at(v), at(w)));
        for (int q = 0; q < int(roots_.size()); ++q)
            if (roots_[q] == root) return q;
        return -1;
    }

private:
    struct Run {
        bool positive;
        int begin, end;  // inclusive sample range along u
    };

    static double mix(double a, double b, double s) { return (1.0 - s) * a + s * b; }

    void add_run(bool positive, int begin, int end) {
        parent_.push_back(int(runs_.size()));
        runs_.push_back({positive, begin, end});
    }

    int find(int x) {
        while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
        return x;
    }

    int run_at(int i, int j, int k) const {
        const int row = k * side_ + j;
        const int first = row_first_[row];
        return row_count_[row] == 1 || i <= runs_[first].end ? first : first + 1;
    }

    void connect_rows(int ra, int rb) {
        for (int x = row_first_[ra]; x < row_first_[ra] + row_count_[ra]; ++x)
            for (int y = row_first_[rb]; y < row_first_[rb] + row_count_[rb]; ++y) {
                const Run &p = runs_[x], &q = runs_[y];
                if (std::max(p.begin, q.begin) > std::min(p.end, q.end)) continue;
                if (p.positive == q.positive) {
                    const int a = find(x), b = find(y);
                    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
                } else {
                    contacts_.push_back({x, y});
                }
            }
    }

    static void touch(OracleResult& r, int a, int b) {
        if (a == b || a < 0 || b < 0) return;
        r.adjacent[a] |= std::uint16_t(1u << b);
        r.adjacent[b] |= std::uint16_t(1u << a);
    }

    // Face saddles of all 6 faces and body critical points (found by Newton
    // from a grid of starts), whose value is within `band` of 0 and which
    // lie in (a slightly enlarged) closed cell.
    static bool near_degenerate(const std::array<double, 8>& t, double band) {
        for (int f = 0; f < 6; ++f) {
            const auto& c = cube::kFaceCorners[f];
            const double p00 = t[c[0]], p10 = t[c[1]], p11 = t[c[2]], p01 = t[c[3]];
            const double eta = p00 - p10 - p01 + p11;
            if (eta == 0.0) continue;
            const double s0 = (p00 - p01) / eta, t0 = (p00 - p10) / eta;
            const double gamma = (p00 * p11 - p10 * p01) / eta;
            if (s0 >= -0.02 && s0 <= 1.02 && t0 >= -0.02 && t0 <= 1.02 &&
                std::abs(gamma) < band)
                return true;
        }
        // f(u,v,w) = Σ corner weights; its gradient and Hessian directly.
        const auto field = [&](const double* p, double* g, double h[3][3]) {
            double value = 0.0;
            for (int a = 0; a < 3; ++a) {
                g[a] = 0.0;
                for (int b = 0; b < 3; ++b) h[a][b] = 0.0;
            }
            for (int c = 0; c < 8; ++c) {
                const auto& o = cube::kCornerOffset[c];
                double wgt[3], dw[3];
                for (int a = 0; a < 3; ++a) {
                    wgt[a] = o[a] ? p[a] : 1.0 - p[a];
                    dw[a] = o[a] ? 1.0 : -1.0;
                }
                value += t[c] * wgt[0] * wgt[1] * wgt[2];
                for (int a = 0; a < 3; ++a) {
                    const int b = (a + 1) % 3, d = (a + 2) % 3;
                    g[a] += t[c] * dw[a] * wgt[b] * wgt[d];
                    h[a][b] += t[c] * dw[a] * dw[b] * wgt[d];
                    h[b][a] += t[c] * dw[a] * dw[b] * wgt[d];
                }
            }
            return value;
        };
        for (int s = 0; s < 27; ++s) {
            double p[3] = {-0.25 + 0.75 * (s % 3), -0.25 + 0.75 * (s / 3 % 3),
                           -0.25 + 0.75 * (s / 9)};
            bool converged = false;
            for (int it = 0; it < 40; ++it) {
                double g[3], h[3][3];
                field(p, g, h);
                // Solve h·d = g by Cramer's rule.
                const double det = h[0][0] * (h[1][1] * h[2][2] - h[1][2] * h[2][1]) -
                                   h[0][1] * (h[1][0] * h[2][2] - h[1][2] * h[2][0]) +
                                   h[0][2] * (h[1][0] * h[2][1] - h[1][1] * h[2][0]);
                if (det == 0.0 || !std::isfinite(det)) break;
                double d[3];
                for (int col = 0; col < 3; ++col) {
                    double m[3][3];
                    for (int a = 0; a < 3; ++a)
                        for (int b = 0; b < 3; ++b) m[a][b] = b == col ? g[a] : h[a][b];
                    d[col] = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                              m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                              m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])) /
                             det;
                }
                double step = 0.0;
                for (int a = 0; a < 3; ++a) {
                    p[a] -= d[a];
                    step = std::max(step, std::abs(d[a]));
                }
                if (std::abs(p[0]) > 1e3 || std::abs(p[1]) > 1e3 || std::abs(p[2]) > 1e3) break;
                if (step < 1e-13) {
                    converged = true;
                    break;
                }
            }
            if (!converged) continue;
            bool inside = true;
            for (double x : p) inside &= x >= -0.02 && x <= 1.02;
            double g[3], h[3][3];
            if (inside && std::abs(field(p, g, h)) < band) return true;
        }
        return false;
    }

    OracleParams params_;
    int side_;
    std::vector<int> row_first_, row_count_;
    std::vector<Run> runs_;
    std::vector<int> parent_;
    std::vector<std::pair<int, int>> contacts_;
    std::vector<int> roots_;
};

}  // namespace isoray::oracle
