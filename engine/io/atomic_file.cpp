#include "engine/io/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <string>
#include <system_error>

#include "engine/exceptions.h"

namespace isoray {

std::filesystem::path temporary_beside(const std::filesystem::path& target) {
    static std::atomic<unsigned> counter{0};
    // Built by appending: GCC 12 reports a false -Wrestrict on the
    // equivalent chain of operator+.
    std::string name(1, '.');
    name += target.stem().string();
    name += ".tmp-";
    name += std::to_string(::getpid());
    name += '-';
    name += std::to_string(counter++);
    name += target.extension().string();
    return target.parent_path() / name;
}

void write_file_atomically(
    const std::filesystem::path& target,
    const std::function<bool(const std::filesystem::path& tmp)>& write) {
    namespace fs = std::filesystem;
    const fs::path folder =
        target.parent_path().empty() ? fs::path(".") : target.parent_path();
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
        throw IoError("cannot write '" + target.string() + "': folder '" +
                      folder.string() + "' does not exist");
    if (fs::is_directory(target, ec))
        throw IoError("cannot write '" + target.string() +
                      "': it is a directory");
    const fs::path tmp = temporary_beside(target);
    bool ok = false;
    try {
        ok = write(tmp);
    } catch (...) {
        fs::remove(tmp, ec);
        throw;
    }
    if (!ok) {
        fs::remove(tmp, ec);
        throw IoError("cannot write '" + target.string() + "'");
    }
    fs::rename(tmp, target, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw IoError("cannot write '" + target.string() + "': " +
                      ec.message());
    }
}

}  // namespace isoray
