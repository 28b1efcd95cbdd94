# Errors, binary and text files, atomic writes, hashes, time formats, the version: what every
# other part uses, and nothing of hemiface's own.
hemiface_add_library(
  NAME hemiface_util
  SRCS
    atomic_file.cc
    csv.cc
    file_hash.cc
    time_format.cc
  PUBLIC_LINK
    Eigen3::Eigen
  PRIVATE_LINK
    OpenSSL::Crypto
)
