// Writes a generated volume as a raw file and prints the flags that read it
// (scripts/mpi-report.sh's input):
//
//   build/bench/isoray_write_volume gen:gyroid:512 /tmp/gyroid512.raw
//   → --dims 512 512 512 --dtype float32

#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>

#include "engine/io/atomic_file.h"
#include "engine/volume/generate_volume.h"

int main(int argc, char** argv) {
    if (argc != 3) {
        std::cerr << "usage: isoray_write_volume gen:SPEC OUT.raw\n";
        return 2;
    }
    try {
        const isoray::GeneratedVolume g = isoray::generate_volume(argv[1]);
        const auto bytes = g.volume.bytes();
        isoray::write_file_atomically(argv[2], [&](const std::filesystem::path& tmp) {
            std::FILE* f = std::fopen(tmp.c_str(), "wb");
            if (!f) return false;
            const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
            return std::fclose(f) == 0 && ok;
        });
        const Eigen::Vector3i d = g.volume.view().dims();
        std::cout << "--dims " << d.x() << " " << d.y() << " " << d.z() << " --dtype "
                  << isoray::dtype_name(g.volume.view().dtype) << "\n";
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "isoray_write_volume: " << e.what() << "\n";
        return 1;
    }
}
