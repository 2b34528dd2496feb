#pragma once
//! \file
//! \brief Atomic file output: write to a temporary file in the target's
//! folder, then rename it over the target. A failed or interrupted write
//! leaves no partial file behind (rename within one file system is atomic).

#include <filesystem>
#include <functional>

namespace isoray {

//! A fresh path beside `target`, in its folder (hidden, named after it and
//! this process, keeping its extension), for files that become `target`
//! or are removed.
std::filesystem::path temporary_beside(const std::filesystem::path& target);

//! Calls `write(tmp)` with a fresh temporary path beside `target` that keeps
//! the target's extension (writers that dispatch on it still work), then
//! renames `tmp` to `target`.
//! \throw IoError if the folder is missing or not writable, `write` returns
//!        false, or the rename fails; the temporary file is removed first.
//!        Exceptions thrown by `write` propagate after the same clean-up.
void write_file_atomically(
    const std::filesystem::path& target,
    const std::function<bool(const std::filesystem::path& tmp)>& write);

}  // namespace isoray
