#pragma once
/// @file Files that appear complete or not at all: written under a temporary name beside the
/// target (`<path>.partial.<pid>`), flushed to the storage, then renamed onto `path`. A reader
/// (another process, another node of a cluster on shared storage) sees the old file or the new
/// one, never a half-written one; a writer killed midway leaves only its `.partial.<pid>`.

#include <string>
#include <string_view>
#include <vector>

namespace polygmap {

/// Writes `content` to `path` atomically (see above), replacing any file there.
/// @throws InputError "<path>: cannot write (<reason>)" (the temporary file is removed).
void writeFileAtomic(const std::string& path, std::string_view content);

/// Makes the output folder `dir` (with its parents) and refuses, before a command's work starts,
/// an output that could not be written at its end: InputError "<dir>: cannot create the output
/// folder (...)", "<dir>: is not a folder", "<dir>: cannot write into the output folder (...)" (a
/// probe file is created and removed) or "<dir>/<name>: is a folder, not a file" (or "is not a
/// regular file") for one of `files` that exists and is not a regular file.
void prepareOutputFolder(const std::string& dir, const std::vector<std::string>& files);

}  // namespace polygmap
