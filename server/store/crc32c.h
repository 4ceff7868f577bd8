#ifndef RBPLAN_SERVER_STORE_CRC32C_H_
#define RBPLAN_SERVER_STORE_CRC32C_H_

#include <cstdint>

#include "absl/strings/string_view.h"

namespace rbplan::server {

// CRC-32C (Castagnoli, as iSCSI, ext4 and LevelDB use it): the stored
// snapshot's checksum. It tells a truncated or damaged value from a real one
// (every burst of up to 32 bits, every odd number of flipped bits); it is not
// cryptographic. With SSE4.2 (checked at run time) the processor's crc32
// instruction does 8 bytes at a time, about 20x the table's speed — the
// checksum runs on every accepted step.
uint32_t Crc32c(absl::string_view bytes);

// The same by table, one byte at a time, on any processor (what Crc32c falls
// back to; public so that tests compare the two).
uint32_t Crc32cPortable(absl::string_view bytes);

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_CRC32C_H_
