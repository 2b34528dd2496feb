#include "engine/quality/plot_report.h"

#include <plplot.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <string_view>
#include <utility>

#include "engine/io/atomic_file.h"
#include "engine/exceptions.h"

namespace isoray {

namespace {

// PLplot's state (current stream, device list) is process-global.
std::mutex& plplot_mutex() {
    static std::mutex m;
    return m;
}

bool has_pngcairo() {
    PLINT n = 64;
    std::array<const char*, 64> menu{};
    std::array<const char*, 64> devs{};
    const char** menu_p = menu.data();
    const char** devs_p = devs.data();
    plgDevs(&menu_p, &devs_p, &n);
    for (PLINT i = 0; i < n; ++i)
        if (devs[std::size_t(i)] && std::string_view(devs[std::size_t(i)]) == "pngcairo")
            return true;
    return false;
}

// cmap0: 0 background white, 1 axes black, then series colours chosen to be
// distinguishable (Okabe–Ito palette).
constexpr int kFirstSeriesColour = 2;
constexpr std::array<std::array<PLINT, 3>, 10> kPalette = {{
    {255, 255, 255}, {0, 0, 0},       {0, 114, 178},  {213, 94, 0},
    {0, 158, 115},   {204, 121, 167}, {230, 159, 0},  {86, 180, 233},
    {120, 120, 120}, {240, 228, 66},
}};

struct Range {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    void add(double v) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    void pad(double fraction, bool keep_zero) {
        if (!(lo <= hi)) lo = 0, hi = 1;
        if (hi == lo) {
            const double d = lo == 0 ? 1.0 : std::abs(lo) * 0.1;
            lo -= d;
            hi += d;
        }
        const double d = (hi - lo) * fraction;
        if (!(keep_zero && lo == 0.0)) lo -= d;
        hi += d;
    }
};

void draw(const PlotSpec& spec, const std::filesystem::path& file) {
    plsdev("pngcairo");
    plsfnam(file.c_str());
    plspage(0, 0, spec.width_px, spec.height_px, 0, 0);
    std::array<PLINT, kPalette.size()> r{}, g{}, b{};
    for (std::size_t i = 0; i < kPalette.size(); ++i) {
        r[i] = kPalette[i][0];
        g[i] = kPalette[i][1];
        b[i] = kPalette[i][2];
    }
    plscmap0(r.data(), g.data(), b.data(), PLINT(kPalette.size()));
    plinit();

    const auto tx = [&](double x) { return spec.log_x ? std::log10(x) : x; };
    Range xr, yr;
    for (const PlotSeries& s : spec.series)
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            xr.add(tx(s.x[i]));
            yr.add(s.y[i]);
        }
    if (spec.log_x && xr.lo <= xr.hi) {
        // Whole decades, so that a narrow range still gets labelled ticks.
        xr.lo = std::floor(xr.lo);
        xr.hi = std::max(std::ceil(xr.hi), xr.lo + 1.0);
    } else {
        xr.pad(0.02, true);
    }
    // Non-negative data start at 0; the top keeps room for the legend.
    if (yr.lo >= 0.0) yr.lo = 0.0;
    yr.pad(0.0, true);
    yr.hi += 0.3 * (yr.hi - yr.lo);
    plcol0(1);
    plschr(0, 1.1);
    plenv(xr.lo, xr.hi, yr.lo, yr.hi, 0, spec.log_x ? 10 : 2);
    pllab(spec.x_label.c_str(), spec.y_label.c_str(), spec.title.c_str());
    if (!spec.note.empty()) {
        plschr(0, 0.8);
        plmtex("t", -1.5, 0.02, 0.0, spec.note.c_str());
        plschr(0, 1.1);
    }

    const std::size_t n = spec.series.size();
    std::vector<PLINT> opts(n), colours(n), styles(n, 1), symbols_n(n, 1);
    std::vector<PLFLT> widths(n, 2.0), scales(n, 1.0);
    std::vector<const char*> text(n), symbols(n, "#(728)");
    for (std::size_t k = 0; k < n; ++k) {
        const PlotSeries& s = spec.series[k];
        const PLINT colour =
            PLINT(kFirstSeriesColour + int(k % (kPalette.size() - 2)));
        colours[k] = colour;
        text[k] = s.label.c_str();
        opts[k] = (s.line ? PL_LEGEND_LINE : 0) | (s.points ? PL_LEGEND_SYMBOL : 0);
        if (opts[k] == 0) opts[k] = PL_LEGEND_LINE;
        std::vector<PLFLT> x(s.x.size()), y(s.y.begin(), s.y.end());
        for (std::size_t i = 0; i < x.size(); ++i) x[i] = tx(s.x[i]);
        plcol0(colour);
        plwidth(2.0);
        if (s.line && x.size() > 1) plline(PLINT(x.size()), x.data(), y.data());
        if (s.points && !x.empty()) plstring(PLINT(x.size()), x.data(), y.data(), "#(728)");
    }
    plwidth(1.0);
    if (n > 0) {
        PLFLT lw = 0, lh = 0;
        plscol0a(0, 255, 255, 255, 0.85);
        pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
                 PL_POSITION_TOP | PL_POSITION_RIGHT | PL_POSITION_INSIDE, 0.02,
                 0.02, 0.08, 0, 1, 1, 0, 0, PLINT(n), opts.data(), 1.0, 0.9, 2.0,
                 0.0, colours.data(), text.data(), nullptr, nullptr, nullptr,
                 nullptr, colours.data(), styles.data(), widths.data(),
                 colours.data(), scales.data(), symbols_n.data(), symbols.data());
    }
    plend1();
}

}  // namespace

PlotSeries histogram_steps(std::string label, const std::vector<double>& edges,
                           const std::vector<double>& values) {
    PlotSeries s;
    s.label = std::move(label);
    if (edges.size() != values.size() + 1)
        throw InvalidInput("histogram: need one more edge than values");
    for (std::size_t b = 0; b < values.size(); ++b) {
        s.x.push_back(edges[b]);
        s.y.push_back(values[b]);
        s.x.push_back(edges[b + 1]);
        s.y.push_back(values[b]);
    }
    return s;
}

void write_plot_png(const PlotSpec& spec, const std::filesystem::path& path) {
    for (const PlotSeries& s : spec.series) {
        if (s.x.size() != s.y.size())
            throw InvalidInput("plot '" + spec.title + "': series '" + s.label +
                               "' has x and y of different lengths");
        if (spec.log_x)
            for (double x : s.x)
                if (!(x > 0.0))
                    throw InvalidInput("plot '" + spec.title +
                                       "': log x axis needs x > 0");
    }
    const std::lock_guard<std::mutex> lock(plplot_mutex());
    if (!has_pngcairo())
        throw IoError("PLplot's pngcairo device is not available (install "
                      "plplot-driver-cairo)");
    write_file_atomically(path, [&](const std::filesystem::path& tmp) {
        PLINT stream = 0;
        plmkstrm(&stream);
        draw(spec, tmp);
        std::error_code ec;
        return std::filesystem::file_size(tmp, ec) > 0 && !ec;
    });
}

}  // namespace isoray
