#pragma once
/// @file Files that appear complete or not at all: written under a temporary name beside the
/// target (`<path>.partial.<pid>`), flushed to the storage, then renamed onto `path`. A reader
/// (another process, another node of a cluster on shared storage) sees the old file or the new
/// one, never a half-written one; a writer killed midway leaves only its `.partial.<pid>`.

#include <string>
#include <string_view>

namespace polygmap {

/// Writes `content` to `path` atomically (see above), replacing any file there.
/// @throws InputError "<path>: cannot write (<reason>)" (the temporary file is removed).
void writeFileAtomic(const std::string& path, std::string_view content);

}  // namespace polygmap
