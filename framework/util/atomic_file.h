#pragma once
// Writing a file so that a reader, a kill or a crash at any moment sees the old file or the
// new one, never a partial one: `hemiface annotate`'s saves and every JSON file hemiface
// writes (cli/json_file.h).

#include <string>

namespace hemiface {

// Writes `bytes` to `path` through a temporary file in the same folder (named
// ".hemiface-save-XXXXXX"), fsync, rename over `path`, fsync of the folder: a reader or a
// crash sees the old file or the new one. Throws Error(kOutput) on failure and removes the
// temporary file; `path` is then unchanged.
void WriteFileAtomically(const std::string& path, const std::string& bytes);

// Removes temporary files WriteFileAtomically left in `directory` when it was killed.
// Returns how many it removed.
int RemoveStaleTemporaries(const std::string& directory);

}  // namespace hemiface
