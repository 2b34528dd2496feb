#pragma once
// A digital elevation model read through GDAL: any raster GDAL reads
// (GeoTIFF, SRTM .hgt, ESRI ASCII grid, ...), band 1, as metres on a grid
// of metres.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace terrain {

struct Dem {
    int width = 0;   // pixels (columns, west to east)
    int height = 0;  // pixels (rows, north to south)
    double cell_x = 0, cell_y = 0;  // metres a pixel, east and north
    // Metres, row-major, row 0 the northernmost (GDAL's order).
    std::vector<double> elevation;
    std::size_t filled = 0;   // no-data pixels filled (NoData::Fill)
    std::size_t cropped = 0;  // pixels cropped away (NoData::Crop)
    std::string driver;      // GDAL's short name, e.g. GTiff
    bool geographic = false; // degrees on the ground, turned into metres
    double at(int col, int row) const { return elevation[std::size_t(row) * std::size_t(width) + std::size_t(col)]; }
};

// What to do with no-data pixels.
enum class NoData {
    Refuse,  // an error naming how many and the first
    Fill,    // filled from their neighbours (GDALFillNodata)
    Crop,    // the largest axis-aligned rectangle of pixels without any
};

struct ReadDemParams {
    NoData nodata = NoData::Refuse;
};

// Pixel sizes: a projected raster's linear units (metres, feet...) become
// metres; a geographic one's degrees become metres at its centre latitude
// (the WGS 84 ellipsoid's lengths of a degree). Elevations in feet (band
// unit "ft") become metres, any other unit is taken as metres.
// Throws isoray::IoError for a missing or unreadable file, and
// isoray::InvalidInput for a raster that is no DEM (fewer than 2 × 2
// pixels, a rotated or missing geotransform, non-finite elevations) or has
// no-data pixels (unless filled or cropped, and then for those left
// unfilled or a crop smaller than 2 × 2), with GDAL's own message where it
// gave one.
Dem read_dem(const std::filesystem::path& path, const ReadDemParams& params = {});

// A synthetic DEM of pixels × pixels: fractal hills (libnoise Perlin, an
// eighth of the side across, octaves down to a few pixels) from 0 to
// `relief` metres, for sizes no shipped DEM has. Throws isoray::UsageError
// for a size outside 2..kMaxSyntheticPixels.
inline constexpr int kMaxSyntheticPixels = 8192;
struct SyntheticDemParams {
    double cell = 30;     // metres a pixel (SRTM's 1 arc-second)
    double relief = 300;  // metres, lowest to highest
    int seed = 1;
};
Dem synthetic_dem(int pixels, const SyntheticDemParams& params = {});

}  // namespace terrain
