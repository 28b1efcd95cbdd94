#pragma once
#include <string>

namespace hemiface {

// Lower-case hex SHA-256 of a file's bytes. Throws Error(kInput) if unreadable.
std::string Sha256OfFile(const std::string& path);

// Lower-case hex SHA-256 of `bytes`.
std::string Sha256OfBytes(const std::string& bytes);

}  // namespace hemiface
