#pragma once
//! \file
//! \brief PNG line and point plots for the comparison report, drawn with
//! PLplot's `pngcairo` device (Debian packages libplplot-dev and
//! plplot-driver-cairo; works headless, no display needed).
//!
//! PLplot keeps global state, so calls are serialised by a mutex; each plot
//! opens and ends its own PLplot stream.

#include <filesystem>
#include <string>
#include <vector>

namespace isoray {

struct PlotSeries {
    std::string label;
    std::vector<double> x;
    std::vector<double> y;
    bool line = true;     //!< join the points
    bool points = false;  //!< mark each point
};

struct PlotSpec {
    std::string title;
    std::string x_label;
    std::string y_label;
    std::vector<PlotSeries> series;
    bool log_x = false;  //!< logarithmic x axis (x values must be > 0)
    //! A line of text under the title (e.g. what is missing), may be empty.
    std::string note;
    int width_px = 960;
    int height_px = 640;
};

//! Draws `spec` into a PNG at `path`, written atomically. Series with no
//! points are listed in the legend only.
//! \throw IoError if PLplot's pngcairo device is unavailable or the file
//!        cannot be written; InvalidInput if a series' x and y differ in
//!        length or log_x is set with a non-positive x.
void write_plot_png(const PlotSpec& spec, const std::filesystem::path& path);

//! A histogram as a step line: bin b spans [edges[b], edges[b+1]) with
//! height values[b]; returns the staircase's vertices.
PlotSeries histogram_steps(std::string label, const std::vector<double>& edges,
                           const std::vector<double>& values);

}  // namespace isoray
