#include <libnoise/noise.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "dem.h"
#include "engine/exceptions.h"

namespace terrain {

Dem synthetic_dem(int pixels, const SyntheticDemParams& params) {
    if (pixels < 2 || pixels > kMaxSyntheticPixels)
        throw isoray::UsageError("--synthetic must be 2.." + std::to_string(kMaxSyntheticPixels) +
                                 " pixels a side");
    Dem dem;
    dem.width = dem.height = pixels;
    dem.cell_x = dem.cell_y = params.cell;
    dem.driver = "synthetic";
    // Hills about an eighth of the side across, and their finer octaves
    // down to a few pixels.
    noise::module::Perlin n;
    n.SetFrequency(8.0 / (params.cell * pixels));
    n.SetOctaveCount(std::clamp(int(std::log2(double(pixels) / 8)), 1, 6));
    n.SetPersistence(0.5);
    n.SetSeed(params.seed);
    dem.elevation.resize(std::size_t(pixels) * std::size_t(pixels));
    for (int row = 0; row < pixels; ++row)
        for (int col = 0; col < pixels; ++col) {
            const double x = params.cell * col, y = params.cell * (pixels - 1 - row);
            const double v = std::clamp(0.5 + 0.5 * n.GetValue(x, y, 0.0), 0.0, 1.0);
            dem.elevation[std::size_t(row) * std::size_t(pixels) + std::size_t(col)] =
                params.relief * v;
        }
    return dem;
}

}  // namespace terrain
