// Reading an input file whole, with a bound: no reader of outside input slurps a stream without
// one (/dev/zero, a FIFO, a file of gigabytes). Shared by the model loader and the YAML readers.
#pragma once

#include <cstddef>
#include <string>

namespace beliefguard::io {

/// The file's bytes. Throws InputError naming `path`: "cannot open WHAT: reason" when it cannot be
/// opened, "cannot read WHAT" on a read error, at FILE:LINE:COL of the first NUL byte ("not
/// text"), and "larger than LIMIT" as soon as more than `max_bytes` have been read, where
/// `limit` says the bound and how to change it ("the model memory limit of 1024 MB (…)").
/// Reads in chunks, so refusing a huge input never holds more than `max_bytes` plus a chunk.
std::string read_text_file(const std::string& path,
                           std::size_t max_bytes,
                           const std::string& what,
                           const std::string& limit);

}  // namespace beliefguard::io
