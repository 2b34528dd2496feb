#pragma once
//! \file
//! \brief Reading scalar volumes: header-less raw files, NRRD files (through
//! Teem) and generator specs, behind one entry point `read_volume`.
//!
//! Every reader validates sizes with `checked_sample_count` before it reads
//! or allocates the samples, so a corrupt header or a wrong `--dims` fails
//! fast with a message instead of attempting a huge allocation.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "engine/volume/volume.h"

namespace isoray {

//! How to interpret a header-less raw file.
struct RawParams {
    VolumeGeometry geometry{};  //!< dims, spacing and origin of the samples
    DType dtype = DType::UInt8;
    bool big_endian = false;  //!< byte order of multi-byte samples in the file
};

//! Reads a header-less raw file: samples of `params.dtype`, x fastest, then
//! y, then z, little endian unless `params.big_endian` (bytes are swapped
//! into native order either way). The file must hold exactly
//! dims.x · dims.y · dims.z · dtype_size bytes.
//!
//! Memory: allocates exactly the validated volume size, once.
//! \throw InvalidInput if the geometry is invalid (`checked_sample_count`) or
//!        the file is shorter ("truncated") or longer ("trailing bytes")
//!        than the dims and dtype need.
//! \throw IoError if the file is missing, not a regular file or unreadable.
Volume read_raw(const std::filesystem::path& path, const RawParams& params);

//! Reads a NRRD volume through Teem: attached (`.nrrd`) or detached
//! (`.nhdr` plus data file) headers; raw, gzip, ascii or hex encoding; any
//! byte order (Teem converts to native).
//!
//! The header is read and validated first, without the data:
//! * the first line must be exactly the magic NRRD0001 to NRRD0005, and
//!   every header line after it a comment ('#'), a "field: value" line with
//!   a NRRD field name or a "key:=value" line (the message names the first
//!   line that is not);
//! * `dimension` must be 3 and `type` one of the eight `DType`s;
//! * the encoding must be raw, gzip, ascii or hex (not bzip2 or Teem's own
//!   zrl);
//! * sizes must pass `checked_sample_count`;
//! * spacing comes from `space directions`, which must be finite,
//!   non-zero and axis-aligned with a positive diagonal (rotated, sheared
//!   or flipped axes are rejected), or else from `spacings` (default 1;
//!   given values must be finite and > 0: nan, zero and negative spacings
//!   are refused, not read as "unknown" or as a flip);
//! * the origin comes from `space origin` (default 0; given, it must be
//!   finite);
//! * at most one detached data file, a regular file (checked before it is
//!   opened, so a FIFO cannot block the read); `data file: LIST`, file-name
//!   patterns and "-" (standard input) are refused as unsupported;
//! * the data file (or the attached file) must hold enough bytes for the
//!   sizes in the header's encoding (for gzip, at 1032:1, deflate's best
//!   ratio), so huge sizes over a tiny file fail before any allocation;
//! * gzip data must start with the gzip magic bytes 1f 8b (Teem would read
//!   data without them as raw bytes).
//!
//! Only then are the samples read and copied into a `Volume` of the same
//! type. Teem's global error state is guarded by a mutex, so concurrent
//! calls are safe (they run one at a time).
//! \note Teem 1.12 does not close its zlib stream (nor free its clean-up
//!       list) when gzip data end early or fail to decode:
//!       each such failure leaks memory inside Teem, out of the caller's
//!       reach (the amount is in docs/performance.md).
//! \throw IoError if the header file or a detached data file it names is
//!        missing, not a regular file (a directory, a FIFO) or unreadable.
//! \throw InvalidInput for a file that is not NRRD, a malformed header, an
//!        unsupported dimension, type, encoding or orientation, absurd
//!        sizes, or data that are truncated or cannot be decoded.
Volume read_nrrd(const std::filesystem::path& path);

//! Overrides and raw-file layout for `read_volume`; every field is optional,
//! mirroring the CLI flags `--dims`, `--dtype`, `--spacing`, `--origin` and
//! `--big-endian`. The explicit `{}` initialisers let call sites name only
//! some fields (`{.dims = d, .dtype = t}`) without GCC 12's
//! -Wmissing-field-initializers.
struct ReadParams {
    std::optional<Eigen::Vector3i> dims{};  //!< samples per axis
    std::optional<DType> dtype{};
    std::optional<Eigen::Vector3d> spacing_world{};  //!< world units
    std::optional<Eigen::Vector3d> origin_world{};   //!< world units
    bool big_endian = false;                         //!< raw files only
};

//! A volume together with what its source says about it.
struct LoadedVolume {
    Volume volume{};
    //! From a generator's default isovalue or a NRRD header comment line
    //! `# suggested isovalue: V`; empty for raw files. Field units.
    std::optional<double> suggested_isovalue{};
    std::string source{};  //!< the spec it was read from
};

//! Reads the volume named by `spec`:
//! * `gen:...` → `generate_volume(spec)`, suggested isovalue = the
//!   generator's default isovalue. No field of `params` applies.
//! * a path ending in `.nrrd` or `.nhdr` (any letter case) → `read_nrrd`.
//!   `params.spacing_world` and `params.origin_world` override the header;
//!   `params.dims` and `params.dtype` may be given but must agree with it;
//!   `params.big_endian` does not apply (the header states the byte order).
//! * anything else → `read_raw`, which needs `params.dims` and
//!   `params.dtype`; spacing defaults to 1 and origin to 0.
//!
//! In every case the samples are then checked to be finite.
//! \throw UsageError if `params.spacing_world` is not finite and > 0 or
//!        `params.origin_world` is not finite (checked before any input is
//!        opened), if a raw file lacks dims or dtype, if dims or dtype
//!        disagree with a NRRD header, or if a field of `params` is given
//!        that does not apply to the kind of input.
//! \throw InvalidInput for bad geometry or data (see `read_raw`,
//!        `read_nrrd`, `generate_volume`), a malformed suggested-isovalue
//!        comment, or a NaN or infinite sample (the message names its
//!        (i, j, k)).
//! \throw IoError if a file cannot be opened or read.
LoadedVolume read_volume(std::string_view spec, const ReadParams& params = {});

//! Where a volume file's samples are and how to decode them: enough to read
//! any box of samples straight from the file (FileSource,
//! engine/io/file_source.h) without loading the volume. The samples are
//! stored as one block, x fastest, then y, then z.
struct VolumeFileLayout {
    VolumeGeometry geometry{};  //!< with the overrides of ReadParams applied
    DType dtype = DType::UInt8;
    //! The file holding the samples: the .nrrd itself, the detached data
    //! file a .nhdr names, or the raw file.
    std::filesystem::path data{};
    std::uint64_t offset = 0;  //!< bytes in `data` before sample 0
    bool big_endian = false;   //!< byte order of multi-byte samples in `data`
    std::optional<double> suggested_isovalue{};  //!< as LoadedVolume's
};

//! The layout of the volume file named by `spec`, found without reading its
//! samples: a raw file (`params.dims` and `params.dtype` needed) or a
//! `.nrrd`/`.nhdr`, with the same overrides, validation, exception types
//! and messages as `read_volume`, plus:
//! * a NRRD must be raw-encoded (its samples at fixed byte offsets); gzip,
//!   ascii and hex are refused, naming the encoding;
//! * the file must hold exactly (raw) or at least (NRRD) the bytes the dims
//!   and dtype need, where a NRRD's samples start as Teem finds them: past
//!   an attached header, `line skip` lines and then `byte skip` bytes, or,
//!   for `byte skip: -1`, as the last bytes of the file (which must not
//!   reach into the header or the skipped lines).
//!
//! The samples are not checked to be finite: FileSource::value_range does.
//! \throw UsageError as `read_volume`, and for a generator spec ("gen:...",
//!        which names no file).
//! \throw InvalidInput as `read_volume`, for a NRRD that is not raw-encoded,
//!        and for a file too short for its samples (the message says
//!        "truncated") or, raw, longer ("trailing bytes").
//! \throw IoError if a file is missing, not a regular file or unreadable.
VolumeFileLayout describe_volume_file(std::string_view spec,
                                      const ReadParams& params = {});

namespace detail {
//! Puts `samples` of type `t`, stored in the given byte order, into native
//! order in place (each sample's bytes reversed where the orders differ).
void to_native_order(std::span<std::byte> samples, DType t, bool big_endian);
}  // namespace detail

}  // namespace isoray
