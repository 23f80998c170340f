// SHA-256 (FIPS 180-4) of a byte string or a file, as 64 lowercase hex digits: the identity
// of a file that provenance records (sidecars' warm starts and teachers, eval JSON's policy
// files, models/index.json), the same digest `sha256sum` prints.
#pragma once

#include <string>

namespace uavarena {

std::string sha256_hex(const std::string& bytes);
// The digest of the file at `path`; throws FileError naming it when it cannot be read.
std::string sha256_file(const std::string& path);

}  // namespace uavarena
